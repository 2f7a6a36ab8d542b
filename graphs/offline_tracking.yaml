# The whole chain on a video file, no ground truth needed:
#   skygraph run graphs/offline_tracking.yaml --set source.path=walk.avi --out DIR
# writes DIR/targets.csv and DIR/overlay.avi. The target is picked as the study
# does: the first head found with clothes under it (or a learned cap:
# --set heads.model=cap.yaml). The scale comes from the video itself (altitude: auto:
# heads seen from 1.5 m to 8 m are searched until a person is confirmed, then the
# scale locks on that head); heads.altitude / clothes.altitude set a known flight height.
graph: offline_tracking
nodes:
  source:   { type: io.video, params: { path: "" } }
  chain:    { type: chains/study.yaml, inputs: { frame: source.frame } }
  targets:  { type: io.targets_csv, inputs: { frame: source.frame, target: chain.target } }
  tracks:   { type: io.mot_csv, inputs: { frame: source.frame, target: chain.target } }
  overlay:  { type: io.overlay_video, inputs: { frame: source.frame, target: chain.target, prediction: chain.prediction } }
