# The chain with trackers.mosse in place of Mean Shift for the head and the clothes:
#   skygraph compare graphs/sim_tracking.yaml graphs/variants/mosse.yaml --scenarios graphs/scenarios
extends: ../sim_tracking.yaml
graph: sim_tracking_mosse
nodes:
  head: { type: trackers.mosse }
  body: { type: trackers.mosse }
