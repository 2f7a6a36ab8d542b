# Closed-loop course: 10 m straight across the blue sheet (the study's simple course).
# With other people: three more in the same clothes crossing and meeting the target, one in other clothes.
scenario: course_sheet_10m_several
seed: 113
ground: simple
altitude: 3.0
frames: 360
exposure_drift: 0.03
noise: 3
goal: [10, 0]
people:
  - { id: 1, target: true, start: [0, 0], heading: 0, clothes: [50, 60, 200], path: [ { for: 9, speed: 1.1 } ] }
  # same clothes: one crossing the target's path, one walking towards it 1.2 m to the side
  - { id: 2, start: [4.0, -3.0], heading: 100, clothes: [50, 60, 200], path: [ { for: 12, speed: 1.0 } ] }
  - { id: 3, start: [10.0, 1.2], heading: 180, clothes: [50, 60, 200], path: [ { for: 12, speed: 1.1 } ] }
  # other clothes, walking alongside for a while
  - { id: 4, start: [1.0, 1.6], heading: -10, clothes: [170, 110, 40], path: [ { for: 12, speed: 1.0 } ] }
