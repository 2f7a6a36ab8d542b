# outdoors_3m_one.yaml with every appearance factor drawn from randomize seed 1085 (make_split.sh)
scenario: outdoors_3m_one_r6
seed: 1085
ground: outdoors
altitude: 3.0
frames: 600
exposure_drift: 0.12
noise: 4.5
wind: { mean: [0.6, 0.2], gust: 0.8, shake: 0.8 }
people:
  - { id: 1, target: true, start: [0, 0], heading: 0, clothes: [50, 60, 200],
      path: [ { for: 5, speed: 0.8 }, { for: 5, speed: 1.6, turn_rate: 8 }, { for: 5, speed: 1.0 }, { for: 5, speed: 1.9, turn_rate: -8 } ] }
randomize: { seed: 1085 }
