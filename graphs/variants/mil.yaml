# The chain with trackers.mil in place of Mean Shift for the head and the clothes:
#   skygraph compare graphs/sim_tracking.yaml graphs/variants/mil.yaml --scenarios graphs/scenarios
extends: ../sim_tracking.yaml
graph: sim_tracking_mil
nodes:
  head: { type: trackers.mil }
  body: { type: trackers.mil }
