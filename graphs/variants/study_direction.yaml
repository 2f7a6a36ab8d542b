# The direction exactly as the study finds and filters it: the shoulder line's normal only
# (no head vector blended in), light angle smoothing, no outlier gate
# (our defaults: head_weight 0.3, heavier smoothing with a 45 deg innovation gate).
extends: ../sim_tracking.yaml
graph: sim_tracking_study_direction
nodes:
  direction: { params: { head_weight: 0 } }
  kalman: { params: { q_angle: 4, q_turn: 1, r_angle: 60, gate_angle: 180 } }
