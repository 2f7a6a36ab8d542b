# Closed loop on the simulator: the vision chain -> predict.kalman -> control.follow ->
# sim.drone, one graph, deterministic (sync). A course is an episode:
#   skygraph run graphs/sim_follow.yaml --set camera.scenario=scenarios/course_turn.yaml --out out/f
# metrics.json has the episode verdict; flight.csv the controller's states and commands;
# drone_truth.csv the true path.
extends: sim_tracking.yaml
graph: sim_follow
nodes:
  camera:   { params: { scenario: scenarios/course_sheet_10m.yaml, pilot: auto } }
  heads:    { inputs: { state: camera.state } }
  # Flying, the chain keeps the Kalman without its position gate and the fixed direction weights:
  # with both (sim_tracking's defaults) the episodes fell 143 -> 135 of 165 (5 profiles x 11 courses
  # x seeds 1-3; sluggish 19 -> 14), each alone 139 / 136; the mechanism is not found yet.
  direction: { params: { adaptive: false } }
  kalman:   { params: { gate_jump: 0 } }
  follow:   { type: control.follow, inputs: { target: kalman.target, prediction: kalman.prediction, state: camera.state, frame: camera.frame } }
  drone:    { type: sim.drone, inputs: { command: follow.command } }
  flight:   { type: io.flight_csv, inputs: { command: follow.command, state: camera.state, frame: camera.frame } }
