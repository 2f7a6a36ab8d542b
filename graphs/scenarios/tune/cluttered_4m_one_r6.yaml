# cluttered_4m_one.yaml with every appearance factor drawn from randomize seed 1065 (make_split.sh)
scenario: cluttered_4m_one_r6
seed: 1065
ground: cluttered
altitude: 4.0
frames: 600
exposure_drift: 0.05
noise: 3.5
people:
  - { id: 1, target: true, start: [0, 0], heading: 0, clothes: [50, 60, 200],
      path: [ { for: 5, speed: 1.2 }, { for: 2, speed: 0 }, { for: 5, speed: 1.3, turn_rate: 10 }, { for: 2, speed: 0 }, { for: 6, speed: 1.2 } ] }
randomize: { seed: 1065 }
