# The chain with trackers.kcf in place of Mean Shift for the head and the clothes:
#   skygraph compare graphs/sim_tracking.yaml graphs/variants/kcf.yaml --scenarios graphs/scenarios
extends: ../sim_tracking.yaml
graph: sim_tracking_kcf
nodes:
  head: { type: trackers.kcf }
  body: { type: trackers.kcf }
