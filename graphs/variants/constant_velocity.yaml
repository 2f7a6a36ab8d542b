# Constant-velocity extrapolation instead of the Kalman filter (no smoothing).
extends: ../sim_tracking.yaml
graph: sim_tracking_constant_velocity
nodes:
  kalman: { type: predict.constant_velocity }
