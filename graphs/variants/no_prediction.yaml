# No predictor: the last position seen is where a lost target is searched for.
extends: ../sim_tracking.yaml
graph: sim_tracking_no_prediction
nodes:
  kalman: { type: predict.none }
