# The chain with the study's redetection: a head is confirmed only next to a gathered particle
# cloud, never from a cloud spread over a ground of the shirt's colour (redetect.spread_heads off)
# nor at a head wearing the clothes while the cloud sits on clutter (redetect.dressed_heads off):
#   skygraph compare graphs/sim_tracking.yaml graphs/variants/study_redetection.yaml --scenarios graphs/scenarios/unseen
extends: ../sim_tracking.yaml
graph: sim_tracking_study_redetection
nodes:
  redetect: { params: { spread_heads: false, dressed_heads: false } }
