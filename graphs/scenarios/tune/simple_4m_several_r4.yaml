# simple_4m_several.yaml with every appearance factor drawn from randomize seed 1033 (make_split.sh)
scenario: simple_4m_several_r4
seed: 1033
ground: simple
altitude: 4.0
frames: 600
exposure_drift: 0.03
noise: 3
people:
  - { id: 1, target: true, start: [0, 0], heading: 0, clothes: [50, 60, 200],
      path: [ { for: 7, speed: 1.2 }, { turn: 90, for: 6, speed: 1.2 }, { for: 7, speed: 1.2, turn_rate: -10 } ] }
  # same clothes, crossing the target's path and passing close beside it
  - { id: 2, start: [4.5, -2.8], heading: 115, clothes: [50, 60, 200], path: [ { for: 20, speed: 1.0 } ] }
  - { id: 3, start: [9, 0.75], heading: 180, clothes: [50, 60, 200], path: [ { for: 20, speed: 1.2 } ] }
  - { id: 4, start: [-1.2, 0.9], heading: 5, clothes: [50, 60, 200], enter_at: 0, path: [ { for: 3, speed: 1.15 }, { for: 17, speed: 0.9, turn_rate: 9 } ] }
  # different clothes
  - { id: 5, start: [2, 2.2], heading: -60, clothes: [170, 110, 40], path: [ { for: 20, speed: 1.1 } ] }
randomize: { seed: 1033 }
