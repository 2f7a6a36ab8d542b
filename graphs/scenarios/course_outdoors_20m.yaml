# Closed-loop course: 20 m on pavement with wind gusts.
scenario: course_outdoors_20m
seed: 120
ground: outdoors
altitude: 3.0
frames: 600
exposure_drift: 0.12
noise: 4.5
wind: { mean: [0.6, 0.2], gust: 0.8, shake: 0.8 }
people:
  - { id: 1, target: true, start: [0, 0], heading: 0, clothes: [50, 60, 200], path: [ { for: 8, speed: 1.2 }, { for: 9, speed: 1.2, turn_rate: -7 } ] }
