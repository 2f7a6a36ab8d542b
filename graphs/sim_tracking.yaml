# The study's image-processing chain on a simulator scenario, scored against the
# ground truth:  skygraph run graphs/sim_tracking.yaml --set camera.scenario=scenarios/outdoors_3m_one.yaml
graph: sim_tracking
nodes:
  camera:   { type: sim.aerial_camera, params: { scenario: scenarios/cluttered_3m_one.yaml } }
  heads:    { type: vision.hough_head, inputs: { frame: camera.frame, state: camera.state, around: kalman.prediction@-1, target: kalman.target@-1 } }
  clothes:  { type: vision.acm_clothes, inputs: { frame: camera.frame, heads: heads.heads, last: kalman.target@-1, state: camera.state } }
  head:     { type: vision.meanshift, params: { part: head },
              inputs: { frame: camera.frame, init: clothes.head, recenter: kalman.target@-1, detections: heads.heads } }
  body:     { type: vision.meanshift, params: { part: body },
              inputs: { frame: camera.frame, init: clothes.body, recenter: kalman.target@-1, scale: head.region } }
  exist:    { type: vision.existence, inputs: { frame: camera.frame, head: head.region, body: body.region, acquired: clothes.body } }
  person:   { type: vision.particular_person, inputs: { frame: camera.frame, target: exist.target, body: body.region, last: kalman.target@-1, prediction: kalman.prediction@-1, state: camera.state } }
  redetect: { type: vision.pf_redetect, inputs: { frame: camera.frame, target: person.target, body: body.region, heads: heads.heads, last: kalman.target@-1 } }
  direction: { type: vision.direction, inputs: { target: redetect.target, frame: camera.frame, state: camera.state } }
  kalman:   { type: predict.kalman, inputs: { target: direction.target } }
  targets:  { type: io.targets_csv, inputs: { frame: camera.frame, target: kalman.target } }
  tracks:   { type: io.mot_csv, inputs: { frame: camera.frame, target: kalman.target } }
  # The stage inputs are the diagnosis (diagnosis.csv: which stage still had the target).
  score:    { type: eval.truth, inputs: { target: kalman.target, truth: camera.truth, heads: heads.heads, clothes: clothes.body,
                                          head_track: head.region, body_track: body.region, exist: exist.target,
                                          person: person.target, redetect: redetect.target } }
  truth:    { type: io.truth_csv, inputs: { truth: camera.truth } }
  overlay:  { type: io.overlay_video, inputs: { frame: camera.frame, target: kalman.target, prediction: kalman.prediction } }
