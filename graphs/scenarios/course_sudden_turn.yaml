# Closed-loop course: Straight, then an instant 120 degree turn.
scenario: course_sudden_turn
seed: 117
ground: cluttered
altitude: 3.0
frames: 480
exposure_drift: 0.05
noise: 3.5
people:
  - { id: 1, target: true, start: [0, 0], heading: 0, clothes: [50, 60, 200], path: [ { for: 7, speed: 1.2 }, { turn: 120, for: 8, speed: 1.2 } ] }
