# cluttered_3m_one.yaml with every appearance factor drawn from randomize seed 1042 (make_split.sh)
scenario: cluttered_3m_one_r3
seed: 1042
ground: cluttered
altitude: 3.0
frames: 600
exposure_drift: 0.05
noise: 3.5
people:
  - { id: 1, target: true, start: [0, 0], heading: 0, clothes: [50, 60, 200],
      path: [ { for: 4, speed: 1.1 }, { for: 12, speed: 1.2, zigzag: 35, period: 3 }, { for: 4, speed: 1.0 } ] }
randomize: { seed: 1042 }
