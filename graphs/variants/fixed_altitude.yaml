# The study's way to the scale: the flight altitude (the drone state's, else 3 m) sets the
# head radius range and the body size, instead of altitude: auto measuring it from the heads.
extends: ../sim_tracking.yaml
graph: sim_tracking_fixed_altitude
nodes:
  heads:   { params: { altitude: 3.0 } }
  clothes: { params: { altitude: 3.0 } }
