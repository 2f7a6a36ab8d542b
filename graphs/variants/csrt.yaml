# The chain with trackers.csrt in place of Mean Shift for the head and the clothes:
#   skygraph compare graphs/sim_tracking.yaml graphs/variants/csrt.yaml --scenarios graphs/scenarios
extends: ../sim_tracking.yaml
graph: sim_tracking_csrt
nodes:
  head: { type: trackers.csrt }
  body: { type: trackers.csrt }
