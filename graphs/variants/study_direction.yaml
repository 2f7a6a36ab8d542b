# The direction exactly as the study finds and filters it: the shoulder line of the whole
# clothes component (arms included), its normal only (no head vector or ground motion blended in), a
# constant turn rate, no outlier gates (our defaults: the torso measured inside an ellipse
# of its size, head_weight 0.15, motion_weight 0.6 or more when the shape jitters more, a decaying
# turn rate, a 25 deg direction gate and a one-body-length position gate).
extends: ../sim_tracking.yaml
graph: sim_tracking_study_direction
nodes:
  person: { params: { torso_kernel: false } }
  direction: { params: { head_weight: 0, motion_weight: 0, adaptive: false } }
  kalman: { params: { q_angle: 4, q_turn: 1, r_angle: 60, gate_angle: 180, turn_damping: 1, orient_body: false, gate_jump: 0 } }
