# The chain sizing its body box the study's way: the camera model's 0.5 m shoulders scaled by the
# head (or the altitude) alone (clothes.silhouette_size 0), so a child is tracked in an adult's box:
#   skygraph compare graphs/sim_tracking.yaml graphs/variants/study_body_size.yaml --scenarios graphs/scenarios/unseen
extends: ../sim_tracking.yaml
graph: sim_tracking_study_body_size
nodes:
  clothes: { params: { silhouette_size: 0 } }
