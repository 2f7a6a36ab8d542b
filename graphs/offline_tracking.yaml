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
  heads:    { type: vision.hough_head, inputs: { frame: source.frame, around: kalman.prediction@-1, target: kalman.target@-1 } }
  clothes:  { type: vision.acm_clothes, inputs: { frame: source.frame, heads: heads.heads, last: kalman.target@-1 } }
  head:     { type: vision.meanshift, params: { part: head },
              inputs: { frame: source.frame, init: clothes.head, recenter: kalman.target@-1, detections: heads.heads } }
  body:     { type: vision.meanshift, params: { part: body },
              inputs: { frame: source.frame, init: clothes.body, recenter: kalman.target@-1, scale: head.region } }
  exist:    { type: vision.existence, inputs: { frame: source.frame, head: head.region, body: body.region, acquired: clothes.body } }
  person:   { type: vision.particular_person, inputs: { frame: source.frame, target: exist.target, body: body.region, last: kalman.target@-1, prediction: kalman.prediction@-1 } }
  redetect: { type: vision.pf_redetect, inputs: { frame: source.frame, target: person.target, body: body.region, heads: heads.heads, last: kalman.target@-1 } }
  direction: { type: vision.direction, inputs: { target: redetect.target } }
  kalman:   { type: predict.kalman, inputs: { target: direction.target } }
  targets:  { type: io.targets_csv, inputs: { frame: source.frame, target: kalman.target } }
  tracks:   { type: io.mot_csv, inputs: { frame: source.frame, target: kalman.target } }
  overlay:  { type: io.overlay_video, inputs: { frame: source.frame, target: kalman.target, prediction: kalman.prediction } }
