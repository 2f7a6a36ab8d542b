# The demo: a synthetic camera, a dark-blob detector, and scoring against the
# pattern's ground truth. Until the simulated AR.Drone graph exists, this is the
# main job: `skygraph run graphs/demo.yaml --stats`.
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
