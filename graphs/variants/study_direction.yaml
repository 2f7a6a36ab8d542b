# The direction exactly as the study finds and filters it: the shoulder line of the whole
# clothes component (arms included), its normal only (no head vector or ground motion blended in), a
# constant turn rate, no outlier gate (our defaults: the torso measured inside an ellipse
# of its size, head_weight 0.15, motion_weight 0.6, a decaying turn rate and a 25 deg innovation gate).
extends: ../sim_tracking.yaml
graph: sim_tracking_study_direction
nodes:
  person: { params: { torso_kernel: false } }
  direction: { params: { head_weight: 0, motion_weight: 0 } }
  kalman: { params: { q_angle: 4, q_turn: 1, r_angle: 60, gate_angle: 180, turn_damping: 1, orient_body: false } }
