// node-mavlink 2.3.0 as the ground station against `skygraph sim serve --mavlink` on loopback:
// heartbeat, a refused OFFBOARD (no setpoint stream yet), arm, mode, takeoff, setpoints; it decodes
// our HEARTBEAT, COMMAND_ACK, telemetry and setpoint echoes, and the vehicle must move. Then the
// autopilot's setpoint-loss rule, and a landing.
//   node node_mavlink_gcs.js PORT px4|ardupilot
const dgram = require('dgram');
const { MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, minimal, common } = require('node-mavlink');

const port = Number(process.argv[2]);
const ap = process.argv[3];
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };
const proto = new MavLinkProtocolV2(255, 190);
const sock = dgram.createSocket('udp4');
let seq = 0;
const got = { hb: null, acks: [], local: null, landed: null, echoes: 0, sysStatus: null, counts: {} };
const fail = (why) => { console.error('FAIL: ' + why); process.exit(1); };
const send = (msg) => sock.send(proto.serialize(msg, seq++ & 255), port, '127.0.0.1');
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

const splitter = new MavLinkPacketSplitter();
splitter.pipe(new MavLinkPacketParser()).on('data', (packet) => {
  const clazz = REGISTRY[packet.header.msgid];
  if (!clazz) return;
  const m = packet.protocol.data(packet.payload, clazz);
  got.counts[clazz.MSG_NAME] = (got.counts[clazz.MSG_NAME] || 0) + 1;
  if (clazz === minimal.Heartbeat) got.hb = m;
  else if (clazz === common.CommandAck) got.acks.push(m);
  else if (clazz === common.LocalPositionNed) got.local = m;
  else if (clazz === common.ExtendedSysState) got.landed = m.landedState;
  else if (clazz === common.PositionTargetLocalNed) got.echoes++;
  else if (clazz === common.SysStatus) got.sysStatus = m;
});
sock.on('message', (buf) => splitter.write(buf));

function heartbeat() {
  const h = new minimal.Heartbeat();
  h.type = minimal.MavType.GCS; h.autopilot = minimal.MavAutopilot.INVALID; h.systemStatus = minimal.MavState.ACTIVE;
  h.mavlinkVersion = 3;
  send(h);
}
function command(cmd, params) {
  const c = new common.CommandLong();
  c.targetSystem = 1; c.targetComponent = 1; c.command = cmd;
  params.forEach((v, i) => { c['_param' + (i + 1)] = v; });
  send(c);
}
async function ack(cmd, ms = 2000) {
  const t0 = Date.now();
  while (Date.now() - t0 < ms) {
    const i = got.acks.findIndex((a) => a.command === cmd);
    if (i >= 0) return got.acks.splice(i, 1)[0].result;
    await sleep(20);
  }
  fail('no COMMAND_ACK for command ' + cmd);
}
let sp = null;  // the setpoint streamed at 20 Hz (null: none)
function setpoint(vx, vy, vz) {
  const s = new common.SetPositionTargetLocalNed();
  s.targetSystem = 1; s.targetComponent = 1; s.coordinateFrame = common.MavFrame.BODY_NED; s.typeMask = 0x05c7;
  s.vx = vx; s.vy = vy; s.vz = vz;
  return s;
}
async function until(what, ok, ms) {
  const t0 = Date.now();
  while (Date.now() - t0 < ms) { if (ok()) return (Date.now() - t0) / 1000; await sleep(20); }
  fail(what + ' within ' + ms / 1000 + ' s');
}

sock.bind(0, async () => {
  heartbeat();
  setInterval(heartbeat, 1000);
  setInterval(() => { if (sp) send(sp); }, 50);
  await until('the vehicle\'s HEARTBEAT', () => got.hb, 5000);
  const want = ap === 'px4' ? minimal.MavAutopilot.PX4 : minimal.MavAutopilot.ARDUPILOTMEGA;
  if (got.hb.autopilot !== want || got.hb.type !== minimal.MavType.QUADROTOR) fail('heartbeat ' + JSON.stringify(got.hb));
  const interval = ack.bind(null, common.MavCmd.SET_MESSAGE_INTERVAL);
  command(common.MavCmd.SET_MESSAGE_INTERVAL, [common.LocalPositionNed.MSG_ID, 20000]);
  if ((await interval()) !== 0) fail('SET_MESSAGE_INTERVAL refused');
  const arm = () => command(common.MavCmd.COMPONENT_ARM_DISARM, [1]);
  const mode = (m) => command(common.MavCmd.DO_SET_MODE, [1, m]);
  if (ap === 'px4') {
    mode(6);
    const r = await ack(common.MavCmd.DO_SET_MODE);
    if (r === 0) fail('OFFBOARD accepted without a setpoint stream');
    console.log('OFFBOARD without setpoints: result ' + r + ' (refused)');
    sp = setpoint(0, 0, 0);
    await sleep(1200);
    mode(6);
    if ((await ack(common.MavCmd.DO_SET_MODE)) !== 0) fail('OFFBOARD refused after 1.2 s of setpoints');
    arm();
    if ((await ack(common.MavCmd.COMPONENT_ARM_DISARM)) !== 0) fail('arm refused');
    sp = setpoint(0, 0, -1.0);  // up
  } else {
    mode(4);
    if ((await ack(common.MavCmd.DO_SET_MODE)) !== 0) fail('GUIDED refused');
    arm();
    if ((await ack(common.MavCmd.COMPONENT_ARM_DISARM)) !== 0) fail('arm refused');
    command(common.MavCmd.NAV_TAKEOFF, [0, 0, 0, NaN, NaN, NaN, 2.0]);
    if ((await ack(common.MavCmd.NAV_TAKEOFF)) !== 0) fail('takeoff refused');
  }
  await until('armed in the HEARTBEAT', () => got.hb.baseMode & 128, 3000);
  const climb = await until('2 m up', () => got.local && got.local.z < -1.9, 10000);
  console.log('HEARTBEAT customMode ' + got.hb.customMode + ', baseMode ' + got.hb.baseMode + '; 2 m up after ' + climb.toFixed(1) + ' s; landed state ' + got.landed);
  if (got.landed !== common.MavLandedState.IN_AIR) fail('landed state ' + got.landed + ' in the air');
  sp = setpoint(1.0, 0, 0);  // forwards 1 m/s
  await sleep(3000);
  const v = Math.hypot(got.local.vx, got.local.vy);
  console.log('flying forwards: ' + v.toFixed(2) + ' m/s over the ground; ' + got.echoes + ' setpoint echoes');
  if (v < 0.7 || v > 1.3) fail('speed ' + v + ' for a 1 m/s setpoint');
  if (ap === 'px4' && got.echoes < 20) fail('no POSITION_TARGET_LOCAL_NED echoes');
  sp = null;  // the setpoint stream stops
  if (ap === 'px4') {
    const t = await until('leaving OFFBOARD', () => got.hb.customMode !== 393216, 3500);
    console.log('setpoints stopped: OFFBOARD left after ' + t.toFixed(1) + ' s (customMode ' + got.hb.customMode + ')');
  } else {
    const t = await until('braking', () => Math.hypot(got.local.vx, got.local.vy) < 0.2, 6000);
    console.log('setpoints stopped: stopped after ' + t.toFixed(1) + ' s, still in mode ' + got.hb.customMode);
    if (t < 2.5) fail('braked before GUID_TIMEOUT (3 s)');
    if (got.hb.customMode !== 4) fail('left GUIDED');
  }
  command(common.MavCmd.NAV_LAND, [0, 0, 0, NaN, NaN, NaN, NaN]);
  if ((await ack(common.MavCmd.NAV_LAND)) !== 0) fail('land refused');
  const down = await until('on the ground', () => got.landed === common.MavLandedState.ON_GROUND, 15000);
  console.log('landed after ' + down.toFixed(1) + ' s; battery ' + (got.sysStatus ? got.sysStatus.batteryRemaining : '?') + ' %; decoded ' + JSON.stringify(got.counts));
  process.exit(0);
});
setTimeout(() => fail('the whole test took over 60 s'), 60000);
