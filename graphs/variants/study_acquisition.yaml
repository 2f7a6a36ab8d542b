# The chain acquiring its target the study's way: clothes only on the ring a hand beyond the head
# (clothes.inner_ring off), so a narrow torso with bare arms, or a dark shirt beside its shadow, is
# not acquired there:
#   skygraph compare graphs/sim_tracking.yaml graphs/variants/study_acquisition.yaml --scenarios graphs/scenarios/unseen
extends: ../sim_tracking.yaml
graph: sim_tracking_study_acquisition
nodes:
  clothes: { params: { inner_ring: false } }
