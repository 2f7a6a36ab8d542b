# Closed-loop course: 10 m straight across the blue sheet (the study's simple course).
scenario: course_sheet_10m
seed: 113
ground: simple
altitude: 3.0
frames: 360
exposure_drift: 0.03
noise: 3
goal: [10, 0]
people:
  - { id: 1, target: true, start: [0, 0], heading: 0, clothes: [50, 60, 200], path: [ { for: 9, speed: 1.1 } ] }
