# Closed-loop course: 50 m across the gym floor, turns both ways (long course).
scenario: course_cluttered_50m
seed: 115
ground: cluttered
altitude: 3.0
frames: 1380
exposure_drift: 0.05
noise: 3.5
people:
  - { id: 1, target: true, start: [0, 0], heading: 0, clothes: [50, 60, 200], path: [ { for: 12, speed: 1.2 }, { for: 10, speed: 1.2, turn_rate: 9 }, { for: 10, speed: 1.2, turn_rate: -9 }, { for: 10, speed: 1.2 } ] }
