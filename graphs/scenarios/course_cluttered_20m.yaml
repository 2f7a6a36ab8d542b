# Closed-loop course: 20 m across the gym floor with a gentle turn (short course).
scenario: course_cluttered_20m
seed: 114
ground: cluttered
altitude: 3.0
frames: 600
exposure_drift: 0.05
noise: 3.5
people:
  - { id: 1, target: true, start: [0, 0], heading: 0, clothes: [50, 60, 200], path: [ { for: 8, speed: 1.2 }, { for: 9, speed: 1.2, turn_rate: 6 } ] }
