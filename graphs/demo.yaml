# The smallest graph: a synthetic camera, a dark-blob detector, and scoring against the
# pattern's ground truth (`skygraph run graphs/demo.yaml --stats`). The main job is
# graphs/ardrone_tracking.yaml (the simulated AR.Drone when no drone is attached).
graph: demo
nodes:
  camera:
    type: util.test_pattern
    params: { frames: 300, radius: 20, noise: 6 }
  head:
    type: util.dark_blob
    inputs: { frame: camera.frame }
    params: { threshold: 60 }
  score:
    type: util.track_error
    inputs: { target: head.target, truth: camera.truth }
