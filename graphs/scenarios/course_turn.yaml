# Closed-loop course: A 90 degree turn over 6 s.
scenario: course_turn
seed: 116
ground: cluttered
altitude: 3.0
frames: 570
exposure_drift: 0.05
noise: 3.5
people:
  - { id: 1, target: true, start: [0, 0], heading: 0, clothes: [50, 60, 200], path: [ { for: 6, speed: 1.2 }, { for: 6, speed: 1.2, turn_rate: 15 }, { for: 6, speed: 1.2 } ] }
