# The study's chain used as a node, an inner node overridden above the use, --set inside it.
#set person.merge=1.5
#set redetect.inputs.last=chain.target@-1
graph: chain_use
nodes:
  kalman:  { params: { gate_jump: 0 } }
  camera:  { type: sim.aerial_camera, params: { scenario: ../scenarios/simple_3m_one.yaml } }
  chain:   { type: ../chains/study.yaml, inputs: { frame: camera.frame, state: { from: camera.state, policy: latest } } }
  targets: { type: io.targets_csv, inputs: { frame: camera.frame, target: chain.target } }
