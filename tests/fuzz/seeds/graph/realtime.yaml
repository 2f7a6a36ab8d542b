graph: rt
executor: realtime
threads: {image: {rate_hz: 30}, control: {}}
nodes:
  a: {type: util.test_pattern, thread: image, params: {frames: 3}}
  b: {type: util.passthrough, thread: control, inputs: {in: {from: a.frame, policy: latest, capacity: 2}}}
#set a.frames=5
