# The standard graph on a PX4 or ArduPilot multicopter: the MAVLink v2 link -> the study's vision
# chain -> Kalman -> the follow controller (velocities) -> setpoints, in the realtime executor with
# an image thread and a control thread, as graphs/ardrone_tracking.yaml does on the AR.Drone.
# With no vehicle attached it flies the simulated one, which this graph starts on loopback (thread
# `sim`; PX4's rules; its camera as RTP/H.264 to port 5600):
#   skygraph run graphs/mavlink_tracking.yaml --stats
#   skygraph run graphs/mavlink_tracking.yaml --set vehicle.autopilot=ardupilot
# A real vehicle (PX4 SITL or a drone whose companion computer forwards MAVLink and streams its
# downward camera as RTP/H.264 to this machine's port 5600):
#   skygraph run graphs/mavlink_tracking.yaml --set drone.host=192.168.8.1
# (the simulator then idles on 127.0.0.1: nobody talks to it; ArduPilot SITL through MAVProxy:
# add --set drone.port=14550 as your router is set). Writes targets.csv, tracks.txt, flight.csv,
# truth.csv + drone_truth.csv (the simulated vehicle's true path), overlay.avi.
graph: mavlink_tracking
executor: realtime
threads: { sim: {}, image: {}, control: {} }
nodes:
  # Already hovering over the walker when the link connects (armed, holding): the link takes it
  # over in the air; start_landed: true makes it arm and take off first.
  vehicle:  { type: sim.mavlink, params: { scenario: scenarios/course_turn.yaml, start_landed: false }, thread: sim }
  truth:    { type: io.truth_csv, inputs: { truth: vehicle.truth }, thread: sim }

  drone:    { type: mavlink.link, params: { host: 127.0.0.1 }, thread: image }
  # The study's chain and the same flying settings as ardrone_tracking.yaml.
  chain:    { type: chains/study.yaml, inputs: { frame: drone.frame, state: drone.state }, thread: image }
  direction: { params: { adaptive: false } }
  kalman:   { params: { gate_jump: 0 } }
  heads:    { params: { lost_planes: turn, lost_level_radius: 10 } }
  # Almost over the person (within 0.5 m), turn only as fast as they walk: follow-me modes are known to
  # yaw about there (MAVLINK.md §3). Sync, multicopter, 11 courses x 10 seeds: 108 of 110 episodes kept
  # (109 without), 6 % less turning.
  follow:   { type: control.follow, params: { calm_radius: 0.5 }, inputs: { target: chain.target, prediction: chain.prediction, state: drone.state, frame: drone.frame }, thread: image }
  targets:  { type: io.targets_csv, inputs: { frame: drone.frame, target: chain.target }, thread: image }
  tracks:   { type: io.mot_csv, inputs: { frame: drone.frame, target: chain.target }, thread: image }
  overlay:  { type: io.overlay_video, inputs: { frame: drone.frame, target: chain.target, prediction: chain.prediction }, thread: image }

  fly:      { type: mavlink.command, inputs: { command: { from: follow.command, policy: fifo, capacity: 4 } }, thread: control }
  flight:   { type: io.flight_csv, inputs: { command: { from: follow.command, policy: fifo, capacity: 4 }, state: { from: drone.state, policy: latest, capacity: 1 } }, thread: control }
