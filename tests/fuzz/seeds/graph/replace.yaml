extends: ../sim_tracking.yaml
nodes:
  body:
    replace: true
    type: trackers.camshift
    inputs: {frame: camera.frame, init: clothes.region}
