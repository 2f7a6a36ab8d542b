# Closed-loop course: 20 m on pavement with wind gusts.
# With other people: three more in the same clothes crossing and meeting the target, one in other clothes.
scenario: course_outdoors_20m_several
seed: 120
ground: outdoors
altitude: 3.0
frames: 600
exposure_drift: 0.12
noise: 4.5
wind: { mean: [0.6, 0.2], gust: 0.8, shake: 0.8 }
people:
  - { id: 1, target: true, start: [0, 0], heading: 0, clothes: [50, 60, 200], path: [ { for: 8, speed: 1.2 }, { for: 9, speed: 1.2, turn_rate: -7 } ] }
  # same clothes: crossing at about 5 m, meeting it 1.2 m to the side at about 10 m, crossing again later
  - { id: 2, start: [5.5, -3.0], heading: 100, clothes: [50, 60, 200], path: [ { for: 20, speed: 1.0 } ] }
  - { id: 3, start: [19.0, 1.2], heading: 180, clothes: [50, 60, 200], path: [ { for: 20, speed: 1.1 } ] }
  - { id: 4, start: [15.0, 3.5], heading: -110, clothes: [50, 60, 200], path: [ { for: 20, speed: 0.9 } ] }
  # other clothes, walking alongside for a while
  - { id: 5, start: [1.0, 1.6], heading: -10, clothes: [170, 110, 40], path: [ { for: 20, speed: 1.0 } ] }
