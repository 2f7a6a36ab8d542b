# The standard graph: the AR.Drone 2.0 link -> the study's vision chain -> Kalman ->
# the follow controller -> the link, in the realtime executor with an image thread and a
# control thread as in the study (the control thread sends and logs the commands). With no drone attached it flies the simulated AR.Drone,
# which this graph starts on loopback (thread `sim`):
#   skygraph run graphs/ardrone_tracking.yaml --stats
# A real drone (join its Wi-Fi first):
#   skygraph run graphs/ardrone_tracking.yaml --set drone.host=192.168.1.1
# (the simulator then idles on 127.0.0.1: nobody connects to it).
# Writes targets.csv, tracks.txt, flight.csv (controller states, commands, navdata = the
# estimated path), truth.csv + drone_truth.csv (the simulated drone's true path), overlay.avi.
graph: ardrone_tracking
executor: realtime
# The controller decides once per frame, right after Kalman, in the image thread (so it also runs
# before anyone is found: takeoff, and while the trackers have nothing); the control thread sends
# each command the moment it is decided (fifo) and logs it.
threads: { sim: {}, image: {}, control: {} }
nodes:
  # Already hovering over the walker when the link connects (the link keeps a flying drone flying);
  # start_landed: true makes it take off first, while the walker walks away.
  simdrone: { type: sim.ardrone, params: { scenario: scenarios/course_turn.yaml, start_landed: false }, thread: sim }
  truth:    { type: io.truth_csv, inputs: { truth: simdrone.truth }, thread: sim }

  drone:    { type: ardrone.link, params: { host: 127.0.0.1 }, thread: image }
  # The study's chain (graphs/chains/study.yaml), every node of it in the image thread. Flying, it keeps
  # the fixed direction weights and the Kalman without its position gate, as in sim_follow.yaml
  # (closed loop: 143 -> 135 of 165 episodes with them).
  chain:    { type: chains/study.yaml, inputs: { frame: drone.frame, state: drone.state }, thread: image }
  direction: { params: { adaptive: false } }
  kalman:   { params: { gate_jump: 0 } }
  # Realtime, a frame's cost is the command's latency: while the target is not seen, the whole frame
  # in one colour plane a frame, in turn (sluggish profile, 10 runs: fly p95 median 21.2 -> 8.6 ms;
  # offline it costs acquisition: tune mean 83.4 -> 79.8, so elsewhere the default stays all), and a
  # lost head of a locked scale sought on the picture shrunk to a 10 px head (sluggish fly p95 10.9 -> 8.9 ms).
  heads:    { params: { lost_planes: turn, lost_level_radius: 10 } }
  follow:   { type: control.follow, inputs: { target: chain.target, prediction: chain.prediction, state: drone.state, frame: drone.frame }, thread: image }
  targets:  { type: io.targets_csv, inputs: { frame: drone.frame, target: chain.target }, thread: image }
  tracks:   { type: io.mot_csv, inputs: { frame: drone.frame, target: chain.target }, thread: image }
  overlay:  { type: io.overlay_video, inputs: { frame: drone.frame, target: chain.target, prediction: chain.prediction }, thread: image }

  fly:      { type: ardrone.command, inputs: { command: { from: follow.command, policy: fifo, capacity: 4 } }, thread: control }
  flight:   { type: io.flight_csv, inputs: { command: { from: follow.command, policy: fifo, capacity: 4 }, state: { from: drone.state, policy: latest, capacity: 1 } }, thread: control }
