# The study's cap case: the target wears a yellow cap (learn it with skygraph learn-cap),
# others are bare-headed, one in the same shirt.
scenario: cap_cluttered_3m
seed: 131
ground: cluttered
altitude: 3.0
frames: 600
exposure_drift: 0.05
noise: 3.5
people:
  - { id: 1, target: true, start: [0, 0], heading: 0, clothes: [50, 60, 200], cap: [40, 200, 230],
      path: [ { for: 6, speed: 1.1 }, { for: 8, speed: 1.2, turn_rate: 14 }, { for: 6, speed: 1.0 } ] }
  - { id: 2, start: [5, -2.5], heading: 120, clothes: [50, 60, 200], path: [ { for: 20, speed: 1.0 } ] }
  - { id: 3, start: [3, 2.5], heading: -100, clothes: [60, 150, 70], path: [ { for: 20, speed: 0.9 } ] }
