# simple_4m_one.yaml with every appearance factor drawn from randomize seed 1022 (make_split.sh)
scenario: simple_4m_one_r3
seed: 1022
ground: simple
altitude: 4.0
frames: 600
exposure_drift: 0.03
noise: 3
people:
  - { id: 1, target: true, start: [0, 0], heading: 0, clothes: [50, 60, 200],
      path: [ { for: 7, speed: 1.2 }, { turn: 90, for: 6, speed: 1.2 }, { for: 7, speed: 1.2, turn_rate: -10 } ] }
randomize: { seed: 1022 }
