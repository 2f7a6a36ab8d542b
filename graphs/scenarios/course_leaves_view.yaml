# Closed-loop course: The target bursts out of view (3 m/s sideways) and stops: lost, then searched for.
scenario: course_leaves_view
seed: 119
ground: cluttered
altitude: 3.0
frames: 540
exposure_drift: 0.05
noise: 3.5
people:
  - { id: 1, target: true, start: [0, 0], heading: 0, clothes: [50, 60, 200], path: [ { for: 4, speed: 1.1 }, { turn: -90, for: 1.5, speed: 3.0 }, { for: 1, speed: 1.2 }, { for: 10, speed: 0 } ] }
