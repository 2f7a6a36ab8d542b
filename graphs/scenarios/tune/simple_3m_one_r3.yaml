# simple_3m_one.yaml with every appearance factor drawn from randomize seed 1002 (make_split.sh)
scenario: simple_3m_one_r3
seed: 1002
ground: simple
altitude: 3.0
frames: 600
exposure_drift: 0.03
noise: 3
people:
  - { id: 1, target: true, start: [0, 0], heading: 0, clothes: [50, 60, 200],
      path: [ { for: 6, speed: 1.1 }, { for: 6, speed: 1.1, turn_rate: 12 }, { for: 8, speed: 1.2, turn_rate: -15 } ] }
randomize: { seed: 1002 }
