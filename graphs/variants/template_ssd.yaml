# The chain with trackers.template_match in place of Mean Shift for the head and the clothes:
#   skygraph compare graphs/sim_tracking.yaml graphs/variants/template_ssd.yaml --scenarios graphs/scenarios
extends: ../sim_tracking.yaml
graph: sim_tracking_template_ssd
nodes:
  head: { type: trackers.template_match, params: { method: ssd } }
  body: { type: trackers.template_match, params: { method: ssd } }
