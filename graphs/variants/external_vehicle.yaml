# The MAVLink standard graph against a vehicle served by another process — `skygraph sim serve
# SCENARIO --mavlink [--autopilot ardupilot]`, PX4 SITL, or any MAVLink v2 peer on 127.0.0.1:14580
# whose camera streams RTP/H.264 to port 5600:
#   skygraph sim serve graphs/scenarios/course_turn.yaml --mavlink --out out/serve &
#   skygraph run graphs/variants/external_vehicle.yaml
# The served vehicle starts on the ground, disarmed: the graph arms it, takes off, climbs to its
# working altitude and acquires the walker on the way. The truth is written by the server.
extends: ../mavlink_tracking.yaml
graph: mavlink_tracking_external
nodes:
  vehicle: ~
  truth: ~
