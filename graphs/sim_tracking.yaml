# The study's image-processing chain on a simulator scenario, scored against the
# ground truth:  skygraph run graphs/sim_tracking.yaml --set camera.scenario=scenarios/outdoors_3m_one.yaml
graph: sim_tracking
nodes:
  camera:   { type: sim.aerial_camera, params: { scenario: scenarios/cluttered_3m_one.yaml } }
  chain:    { type: chains/study.yaml, inputs: { frame: camera.frame, state: camera.state } }
  targets:  { type: io.targets_csv, inputs: { frame: camera.frame, target: chain.target } }
  tracks:   { type: io.mot_csv, inputs: { frame: camera.frame, target: chain.target } }
  # The stage inputs are the diagnosis (diagnosis.csv: which stage still had the target).
  score:    { type: eval.truth, inputs: { target: chain.target, truth: camera.truth, heads: chain.heads, clothes: chain.clothes,
                                          head_track: chain.head_track, body_track: chain.body_track, exist: chain.exist,
                                          person: chain.person, redetect: chain.redetect } }
  truth:    { type: io.truth_csv, inputs: { truth: camera.truth } }
  overlay:  { type: io.overlay_video, inputs: { frame: camera.frame, target: chain.target, prediction: chain.prediction } }
