# Uses the out-of-tree hello.gamma between the built-in camera and detector.
graph: hello
nodes:
  camera: { type: util.test_pattern, params: { frames: 60 } }
  gamma:  { type: hello.gamma, inputs: { in: camera.frame }, params: { gamma: 1.5 } }
  head:   { type: util.dark_blob, inputs: { frame: gamma.out } }
  score:  { type: util.track_error, inputs: { target: head.target, truth: camera.truth } }
