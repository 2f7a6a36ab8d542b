# The chain with the study's particular-person mask: clothes pixels labelled as they are, a
# striped or checked shirt's bands not closed first (person.close_gaps 0):
#   skygraph compare graphs/sim_tracking.yaml graphs/variants/study_labelling.yaml --scenarios graphs/scenarios/unseen
extends: ../sim_tracking.yaml
graph: sim_tracking_study_labelling
nodes:
  person: { params: { close_gaps: 0 } }
