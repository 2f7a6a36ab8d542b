// node-mavlink 2.3.0 as a PX4 vehicle that mavlink.link commands (graphs/variants/external_vehicle.yaml):
// it speaks first only when spoken to, answers every COMMAND_LONG, flies a point mass on the setpoints it
// decodes, and checks them — frame BODY_NED, type mask 0x05C7, target 1/1, a second of them before
// OFFBOARD, arming only on the ground — then waits for the landing the end of the run asks for.
//   node node_mavlink_vehicle.js PORT
const dgram = require('dgram');
const { MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, minimal, common } = require('node-mavlink');

const port = Number(process.argv[2]);
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };
const proto = new MavLinkProtocolV2(1, 1);
const sock = dgram.createSocket('udp4');
const t0 = Date.now();
const now = () => (Date.now() - t0) / 1000;
const fail = (why) => { console.error('FAIL at ' + now().toFixed(2) + ' s: ' + why); process.exit(1); };
let seq = 0, peer = null;
const v = { armed: false, mode: 3 << 16, alt: 0, vz: 0, landing: false, sp: null, spAt: -1, streamFrom: -1 };
const seen = { setpoints: 0, firstSp: -1, offboardAsk: -1, armAsk: -1, land: -1, climbVz: 0, maxAlt: 0, bad: 0, gcsHb: 0 };
const send = (msg) => { if (peer) sock.send(proto.serialize(msg, seq++ & 255), peer.port, peer.address); };

function ack(cmd, result) {
  const a = new common.CommandAck();
  a.command = cmd; a.result = result;
  send(a);
}
function onCommand(c) {
  const R = common.MavResult;
  if (c.command === common.MavCmd.SET_MESSAGE_INTERVAL) return ack(c.command, R.ACCEPTED);
  if (c.command === common.MavCmd.DO_SET_MODE) {
    if (seen.offboardAsk < 0) seen.offboardAsk = now();
    const streaming = v.spAt >= 0 && now() - v.spAt < 0.5 && now() - v.streamFrom >= 1.0;
    if (c._param2 === 6 && !streaming) return ack(c.command, R.DENIED);
    v.mode = c._param2 << 16;
    return ack(c.command, R.ACCEPTED);
  }
  if (c.command === common.MavCmd.COMPONENT_ARM_DISARM) {
    if (c._param1 === 1 && seen.armAsk < 0) seen.armAsk = now();
    if (c._param1 === 1 && v.alt > 0.05) fail('asked to arm a vehicle in the air');
    v.armed = c._param1 === 1;
    return ack(c.command, R.ACCEPTED);
  }
  if (c.command === common.MavCmd.NAV_LAND) {
    if (seen.land < 0) seen.land = now();
    v.landing = true; v.mode = 0x06040000;
    return ack(c.command, R.ACCEPTED);
  }
  ack(c.command, R.UNSUPPORTED);
}
function onSetpoint(s) {
  seen.setpoints++;
  if (seen.firstSp < 0) seen.firstSp = now();
  const ok = s.coordinateFrame === common.MavFrame.BODY_NED && s.typeMask === 0x05c7 && s.targetSystem === 1 &&
             s.targetComponent === 1 && [s.vx, s.vy, s.vz, s.yawRate].every(Number.isFinite);
  if (!ok) { seen.bad++; console.error('bad setpoint ' + JSON.stringify(s)); return; }
  if (v.spAt < 0 || now() - v.spAt > 0.5) v.streamFrom = now();
  v.spAt = now(); v.sp = s;
}

const splitter = new MavLinkPacketSplitter();
splitter.pipe(new MavLinkPacketParser()).on('data', (packet) => {
  const clazz = REGISTRY[packet.header.msgid];
  if (!clazz) return;
  const m = packet.protocol.data(packet.payload, clazz);
  if (clazz === minimal.Heartbeat) seen.gcsHb++;
  else if (clazz === common.CommandLong) onCommand(m);
  else if (clazz === common.SetPositionTargetLocalNed) onSetpoint(m);
});
sock.on('message', (buf, rinfo) => { peer = rinfo; splitter.write(buf); });  // reply to the sender, as PX4 does

setInterval(() => {  // 20 Hz: a point mass on the setpoint, and telemetry
  const offboard = v.mode === 6 << 16 && v.spAt >= 0 && now() - v.spAt < 1.0;
  if (v.landing) v.vz = 0.7;
  else if (v.armed && offboard) v.vz = v.sp.vz;
  else v.vz = 0;
  if (v.armed && offboard && v.sp.vz < 0 && !v.landing) seen.climbVz = Math.min(seen.climbVz, v.sp.vz);
  v.alt = Math.max(0, v.alt - v.vz * 0.05);
  seen.maxAlt = Math.max(seen.maxAlt, v.alt);
  if (v.landing && v.alt === 0) v.armed = false;
  const l = new common.LocalPositionNed();
  l.timeBootMs = Date.now() - t0; l.z = -v.alt; l.vz = v.vz;
  send(l);
  const e = new common.ExtendedSysState();
  e.landedState = v.alt > 0.02 ? (v.landing ? common.MavLandedState.LANDING : common.MavLandedState.IN_AIR) : common.MavLandedState.ON_GROUND;
  send(e);
  const a = new common.Attitude();
  a.timeBootMs = Date.now() - t0;
  send(a);
}, 50);
setInterval(() => {
  const h = new minimal.Heartbeat();
  h.type = minimal.MavType.QUADROTOR; h.autopilot = minimal.MavAutopilot.PX4; h.customMode = v.mode;
  h.baseMode = 1 | (v.armed ? 128 : 0); h.systemStatus = v.armed ? minimal.MavState.ACTIVE : minimal.MavState.STANDBY;
  h.mavlinkVersion = 3;
  send(h);
  const s = new common.SysStatus();
  s.batteryRemaining = 90; s.currentBattery = -1;
  send(s);
}, 500);

sock.bind(port, '127.0.0.1', () => console.log('vehicle listening on ' + port));
const check = setInterval(() => {
  if (seen.land < 0 || v.alt > 0) return;
  clearInterval(check);
  console.log(`setpoints ${seen.setpoints} (bad ${seen.bad}); first ${seen.firstSp.toFixed(2)} s, OFFBOARD asked ${seen.offboardAsk.toFixed(2)} s, ` +
              `arm ${seen.armAsk.toFixed(2)} s, climb vz ${seen.climbVz.toFixed(2)} m/s, up to ${seen.maxAlt.toFixed(2)} m, ` +
              `NAV_LAND at ${seen.land.toFixed(2)} s; ${seen.gcsHb} GCS heartbeats`);
  if (seen.bad > 0) fail('malformed setpoints');
  if (seen.offboardAsk - seen.firstSp < 1.0) fail('OFFBOARD asked before a second of setpoints');
  if (!(seen.armAsk > seen.offboardAsk)) fail('armed before OFFBOARD');
  if (seen.maxAlt < 1.3) fail('never climbed to the takeoff altitude');
  if (seen.climbVz > -0.3) fail('no climb setpoint (vz < 0)');
  if (seen.gcsHb < 2) fail('no GCS heartbeat');
  process.exit(0);
}, 100);
setTimeout(() => fail('no landing within 45 s'), 45000);
