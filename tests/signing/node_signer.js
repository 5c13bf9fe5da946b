// Independent signer / verifier for OffboardLink's signed link: node-mavlink (pinned in
// tests/drivers/peers/install-node-mavlink) with its own SHA-256 (Node's crypto).
//   node node_signer.js NODE_DIR gen OUT.bin     autopilot frames for offboard_signing_test
//   node node_signer.js NODE_DIR check IN.bin     every frame in IN (our link's output) must be
//                                                 signed with the key and verify; exits 1 if not
// The key is node-mavlink's MavLinkPacketSignature.key('cella-signing-test') (SHA-256 of the
// passphrase, as Mission Planner makes keys); offboard_signing_test.cpp derives the same one.
'use strict';
const path = require('path');
const fs = require('fs');
const [nodeDir, mode, file] = process.argv.slice(2);
const nm = require(path.resolve(nodeDir, 'node_modules', 'node-mavlink'));
const { MavLinkProtocolV2, MavLinkPacketSignature, minimal } = nm;
const key = MavLinkPacketSignature.key('cella-signing-test');
const START = MavLinkProtocolV2.SIGNATURE_START_TIME;

function heartbeat(customMode, baseMode) {
  const hb = new minimal.Heartbeat();
  hb.type = 2;  // quadrotor
  hb.autopilot = 12;  // PX4
  hb.baseMode = baseMode;
  hb.customMode = customMode;
  hb.systemStatus = 4;
  hb.mavlinkVersion = 3;
  return hb;
}

if (mode === 'gen') {
  // PX4 autopilot, sysid 1 compid 1, link id 5. Timestamps in ms for node-mavlink's sign()
  // (it stores (ms - 2015-01-01) * 100 in 10 us units).
  const signedProto = new MavLinkProtocolV2(1, 1, MavLinkProtocolV2.IFLAG_SIGNED);
  const plainProto = new MavLinkProtocolV2(1, 1, 0);
  const t0 = START + 1000000;
  const manual = heartbeat(0x00010000, 0x01);  // POSCTL, disarmed
  const offboard = heartbeat(0x00060000, 0x81);  // OFFBOARD, armed
  const f1 = signedProto.sign(signedProto.serialize(manual, 0), 5, key, t0);
  const f2 = signedProto.sign(signedProto.serialize(offboard, 1), 5, key, t0 + 1);
  const tampered = signedProto.sign(signedProto.serialize(manual, 2), 5, key, t0 + 2);
  tampered[tampered.length - 1] ^= 0x01;  // one signature bit
  const unsigned = plainProto.serialize(manual, 3);
  const f3 = signedProto.sign(signedProto.serialize(manual, 4), 5, key, t0 + 3);
  // Order: good, good, replay of the first, tampered, unsigned, good.
  fs.writeFileSync(file, Buffer.concat([f1, f2, f1, tampered, unsigned, f3]));
  process.exit(0);
}

if (mode === 'check') {
  const buf = fs.readFileSync(file);
  let frames = 0, bad = 0;
  for (let off = 0; off < buf.length;) {
    if (buf[off] !== 0xfd) { console.error(`FAIL: no STX at ${off}`); process.exit(1); }
    const len = buf[off + 1];
    const signedFlag = buf[off + 2] & 1;
    const n = 10 + len + 2 + (signedFlag ? 13 : 0);
    const frame = buf.subarray(off, off + n);
    if (!signedFlag) { console.error(`FAIL: frame at ${off} is unsigned`); bad++; }
    else if (!new MavLinkPacketSignature(frame).matches(key)) {
      console.error(`FAIL: frame at ${off} (msgid ${frame.readUIntLE(7, 3)}) does not verify`); bad++;
    }
    frames++;
    off += n;
  }
  console.log(`${frames} frames, ${bad} failed node-mavlink's signature check`);
  process.exit(frames > 0 && bad === 0 ? 0 : 1);
}
console.error('usage: node_signer.js NODE_DIR gen|check FILE');
process.exit(2);
