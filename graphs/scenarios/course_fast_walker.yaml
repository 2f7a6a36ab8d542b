# Closed-loop course: A fast walker (2.2 m/s) for 30 m.
scenario: course_fast_walker
seed: 118
ground: simple
altitude: 3.0
frames: 450
exposure_drift: 0.03
noise: 3
goal: [30.8, 0]
people:
  - { id: 1, target: true, start: [0, 0], heading: 0, clothes: [50, 60, 200], path: [ { for: 14, speed: 2.2 } ] }
