# The standard graph against a drone served by another process — `skygraph sim serve SCENARIO
# --profile P` (a simulated AR.Drone 2.0 on 127.0.0.1) or any other AR.Drone 2.0 peer:
#   skygraph sim serve graphs/scenarios/course_turn.yaml --profile ardrone2_indoor --out out/serve &
#   skygraph run graphs/variants/external_drone.yaml
# The served drone starts on the floor: the graph takes off, climbs to its working altitude and
# acquires the walker on the way. The truth (truth.csv) is written by the server, not here.
extends: ../ardrone_tracking.yaml
graph: ardrone_tracking_external
nodes:
  simdrone: ~
  truth: ~
