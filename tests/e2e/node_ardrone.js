// node-ar-drone 0.3.3, an independent client, against `skygraph sim serve` on loopback:
// navdata, takeoff (callback on HOVERING), a move, land (callback on LANDED), video.
// Usage: node node_ardrone.js VIDEO_OUT  (NODE_PATH points at the installed package)
'use strict';
const fs = require('fs');
const arDrone = require('ar-drone');
const PaVEParser = require('ar-drone/lib/video/PaVEParser');

const out = process.argv[2];
const client = arDrone.createClient({ ip: '127.0.0.1', frameRate: 30 });
const seen = { navdata: 0, demo: 0, hovering: false, landed: false, events: new Set() };
const video = [];
let parsed = 0;
const parser = new PaVEParser();
parser.on('data', () => parsed++);
parser.on('error', (e) => fail('PaVEParser: ' + e.message));

function fail(why) {
  console.error('FAIL: ' + why);
  process.exit(1);
}
const deadline = setTimeout(() => fail('timed out: ' + JSON.stringify({ ...seen, events: [...seen.events] })), 40000);

client.on('navdata', (d) => {
  seen.navdata++;
  if (d.demo) seen.demo++;
});
for (const e of ['takeoff', 'hovering', 'flying', 'landing', 'landed', 'batteryChange'])
  client.on(e, () => seen.events.add(e));
const stream = client.getVideoStream();
stream.on('data', (buf) => {
  video.push(buf);
  parser.write(buf);
});

setTimeout(() => {
  client.takeoff(() => {
    seen.hovering = true;
    console.log('hovering after', seen.navdata, 'navdata packets');
    client.front(0.2);
    client.clockwise(0.3);
    setTimeout(() => {
      client.stop();
      client.land(() => {
        seen.landed = true;
        console.log('landed');
        setTimeout(finish, 500);
      });
    }, 1500);
  });
}, 500);

function finish() {
  clearTimeout(deadline);
  fs.writeFileSync(out, Buffer.concat(video));
  console.log(JSON.stringify({ navdata: seen.navdata, demo: seen.demo, video_bytes: video.reduce((a, b) => a + b.length, 0),
                               pave_frames: parsed, events: [...seen.events] }));
  if (seen.demo < 10) fail('too few demo navdata packets');
  if (parsed < 10) fail('node parsed only ' + parsed + ' PaVE frames');
  for (const e of ['hovering', 'landed']) if (!seen.events.has(e)) fail('no ' + e + ' event');
  client.close ? client.close() : null;
  process.exit(0);
}
