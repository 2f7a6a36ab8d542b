# The direction exactly as the study filters it: light angle smoothing, no outlier gate
# (our defaults: heavier smoothing with a 45 deg innovation gate).
extends: ../sim_tracking.yaml
graph: sim_tracking_study_direction
nodes:
  kalman: { params: { q_angle: 4, q_turn: 1, r_angle: 60, gate_angle: 180 } }
