# The chain with trackers.camshift in place of Mean Shift for the head and the clothes:
#   skygraph compare graphs/sim_tracking.yaml graphs/variants/camshift.yaml --scenarios graphs/scenarios
extends: ../sim_tracking.yaml
graph: sim_tracking_camshift
nodes:
  head: { type: trackers.camshift }
  body: { type: trackers.camshift }
