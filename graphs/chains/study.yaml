# The study's image-processing chain, written once: head candidates (Hough circles) -> the
# clothes under a head (active contour) -> Mean Shift on the head and on the clothes ->
# existence -> the particular person among same-clothes people -> particle-filter redetection
# -> walking direction (head vs shoulders) -> Kalman prediction. A graph uses it as a node:
#
#   chain: { type: chains/study.yaml, inputs: { frame: camera.frame, state: camera.state } }
#   targets: { type: io.targets_csv, inputs: { frame: camera.frame, target: chain.target } }
#
# Its nodes keep their names in the graph: `--set person.merge=1.5`, a variant's
# `head: { type: trackers.kcf }`, or `direction: { params: { adaptive: false } }` written in
# the using graph reach them. The use's `thread:` applies to all of them.
graph: study
inputs:
  frame: { doc: "the camera picture" }
  state: { optional: true, doc: "the drone's state: altitude seeds the scale, velocity the motion cue (a video file has none)" }
outputs:
  target: picture.target          # the person followed, with direction, smoothed
  prediction: picture.prediction  # where they will be next (also while lost)
  heads: picture.heads            # the stage outputs, for diagnosis (eval.truth)
  clothes: picture.clothes
  head_track: picture.head_track
  body_track: picture.body_track
  exist: picture.exist
  person: picture.person
  redetect: picture.redetect
nodes:
  # The chain works on a wider picture shrunk to 640 wide (its thresholds are in 640-wide pixels) and
  # `picture` takes its answers back to the camera's pixels: --set work.width=0 works at any size.
  work:     { type: vision.working_size, inputs: { frame: in.frame } }
  heads:    { type: vision.hough_head, inputs: { frame: work.frame, picture: in.frame, state: in.state, around: kalman.prediction@-1, target: kalman.target@-1 } }
  clothes:  { type: vision.acm_clothes, inputs: { frame: work.frame, heads: heads.heads, last: kalman.target@-1, state: in.state } }
  head:     { type: vision.meanshift, params: { part: head },
              inputs: { frame: work.frame, init: clothes.head, recenter: kalman.target@-1, detections: heads.heads } }
  body:     { type: vision.meanshift, params: { part: body },
              inputs: { frame: work.frame, init: clothes.body, recenter: kalman.target@-1, scale: head.region } }
  exist:    { type: vision.existence, inputs: { frame: work.frame, head: head.region, body: body.region, acquired: clothes.body } }
  person:   { type: vision.particular_person,
              inputs: { frame: work.frame, target: exist.target, body: body.region, last: kalman.target@-1,
                        prediction: kalman.prediction@-1, state: in.state } }
  redetect: { type: vision.pf_redetect,
              inputs: { frame: work.frame, target: person.target, body: body.region, heads: heads.heads, last: kalman.target@-1 } }
  direction: { type: vision.direction, inputs: { target: redetect.target, frame: work.frame, state: in.state } }
  kalman:   { type: predict.kalman, inputs: { target: direction.target } }
  picture:  { type: vision.to_picture,
              inputs: { picture: in.frame, work: work.frame, target: kalman.target, prediction: kalman.prediction,
                        heads: heads.heads, clothes: clothes.body, head_track: head.region, body_track: body.region,
                        exist: exist.target, person: person.target, redetect: redetect.target } }
