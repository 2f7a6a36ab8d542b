graph: loop
nodes:
  a: {type: util.test_pattern, params: {frames: 2}}
  b: {type: util.passthrough, inputs: {in: b.out@-1}}
