# The chain with trackers.template_match in place of Mean Shift for the head and the clothes:
#   skygraph compare graphs/sim_tracking.yaml graphs/variants/template_ncc.yaml --scenarios graphs/scenarios
extends: ../sim_tracking.yaml
graph: sim_tracking_template_ncc
nodes:
  head: { type: trackers.template_match, params: { method: ncc } }
  body: { type: trackers.template_match, params: { method: ncc } }
