# outdoors_4m_one.yaml with every appearance factor drawn from randomize seed 1103 (make_split.sh)
scenario: outdoors_4m_one_r4
seed: 1103
ground: outdoors
altitude: 4.0
frames: 600
exposure_drift: 0.12
noise: 4.5
wind: { mean: [0.6, 0.2], gust: 0.8, shake: 0.8 }
people:
  - { id: 1, target: true, start: [0, 0], heading: 0, clothes: [50, 60, 200],
      path: [ { for: 6, speed: 2.0 }, { for: 6, speed: 2.1, turn_rate: 15 }, { turn: -60, for: 8, speed: 1.8 } ] }
randomize: { seed: 1103 }
