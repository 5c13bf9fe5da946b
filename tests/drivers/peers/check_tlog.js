// Independent peer check: node-mavlink (the npm package, pinned in install-node-mavlink)
// decodes the .tlog written by our encoder and tap. Usage: node check_tlog.js DIR_WITH_NODE_MODULES TLOG EXPECTED_JSON
// Asserts: every record parses with a valid CRC (zero invalid, zero unknown), the record count
// matches, the first records carry exactly the field values the C++ test chose, and every
// streamed setpoint is the expected NED value. Exits non-zero on any mismatch.
'use strict';
const path = require('path');
const fs = require('fs');
const { Readable } = require('stream');
const [nodeDir, tlogPath, expectedPath] = process.argv.slice(2);
const nm = require(path.resolve(nodeDir, 'node_modules', 'node-mavlink'));
const { MavLinkPacketSplitter, MavLinkPacketParser, minimal, common } = nm;
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };

const expected = JSON.parse(fs.readFileSync(expectedPath, 'utf8'));
const tlog = fs.readFileSync(tlogPath);
let failures = 0;
function fail(msg) { console.error('FAIL: ' + msg); failures++; }

// Walk the records the way MAVExplorer does: 8-byte big-endian microseconds, then a frame.
const frames = [], stamps = [];
for (let off = 0; off < tlog.length;) {
  if (off + 8 + 12 > tlog.length) { fail(`truncated record at ${off}`); break; }
  const t = tlog.readBigUInt64BE(off);
  const stx = tlog[off + 8];
  if (stx !== 0xfd) { fail(`record at ${off} does not start with 0xFD`); break; }
  const len = tlog[off + 9], signed = (tlog[off + 10] & 1) ? 13 : 0;
  const n = 10 + len + 2 + signed;
  frames.push(tlog.subarray(off + 8, off + 8 + n));
  stamps.push(t);
  off += 8 + n;
}
if (frames.length !== expected.records) fail(`records: got ${frames.length}, want ${expected.records}`);

const splitter = new MavLinkPacketSplitter({}, { onCrcError: () => fail('CRC error reported by node-mavlink') });
const packets = [];
Readable.from(frames.map(f => Buffer.from(f))).pipe(splitter).pipe(new MavLinkPacketParser())
  .on('data', p => packets.push(p))
  .on('end', () => {
    if (splitter.invalidPackages !== 0) fail(`invalid (bad CRC) packets: ${splitter.invalidPackages}`);
    if (splitter.unknownPackagesCount !== 0) fail(`unknown packets: ${splitter.unknownPackagesCount}`);
    if (packets.length !== frames.length) fail(`decoded ${packets.length} of ${frames.length} frames`);

    const decode = p => p.protocol.data(p.payload, REGISTRY[p.header.msgid]);
    const nameOf = (clazz, source) => {
      const f = clazz.FIELDS.find(x => x.source === source);
      if (!f) throw new Error(`${clazz.MSG_NAME} has no field ${source}`);
      return f.name;
    };
    const same = (got, want, type) => {
      if (Array.isArray(want)) return Array.isArray(got) && got.length === want.length && want.every((w, i) => same(got[i], w, type));
      if (want === 'NaN') return Number.isNaN(got);
      if (typeof got === 'bigint') return got === BigInt(want);
      if (type && type.startsWith('float')) return got === Math.fround(want);
      return got === want;
    };
    expected.explicit.forEach((e, i) => {
      const p = packets[i];
      if (!p) return fail(`missing record ${i}`);
      if (p.header.msgid !== e.msgid) return fail(`record ${i}: msgid ${p.header.msgid}, want ${e.msgid}`);
      if (stamps[i] !== BigInt(e.t_us)) fail(`record ${i}: timestamp ${stamps[i]}, want ${e.t_us}`);
      const clazz = REGISTRY[e.msgid];
      const data = decode(p);
      for (const [k, v] of Object.entries(e.fields)) {
        const f = clazz.FIELDS.find(x => x.source === k);
        const got = data[nameOf(clazz, k)];
        if (!same(got, v, f.type)) fail(`record ${i} ${clazz.MSG_NAME}.${k}: got ${got}, want ${JSON.stringify(v)}`);
      }
    });
    // The offboard session: every setpoint we streamed.
    let setpoints = 0;
    const sp = expected.setpoint_ned;
    packets.slice(expected.explicit.length).forEach((p, i) => {
      if (p.header.msgid !== 84) return;
      setpoints++;
      const d = decode(p);
      if (d.x !== sp.x || d.y !== sp.y || d.z !== sp.z || d.yaw !== Math.fround(sp.yaw) ||
          d.targetSystem !== sp.target_system || d.typeMask !== sp.type_mask) {
        fail(`setpoint ${i}: ${JSON.stringify({ x: d.x, y: d.y, z: d.z, yaw: d.yaw, typeMask: d.typeMask })}`);
      }
    });
    if (setpoints < expected.min_setpoints) fail(`setpoints: ${setpoints}, the autopilot saw ${expected.min_setpoints}`);
    // The mission's end: COMMAND_LONG end_command to the autopilot, params 5..7 NaN (land where it
    // is), and no setpoint after the first one.
    const session = packets.slice(expected.explicit.length);
    const first = session.findIndex(p => p.header.msgid === 76 && decode(p)[nameOf(REGISTRY[76], 'command')] === expected.end_command);
    if (first < 0) {
      fail(`no COMMAND_LONG ${expected.end_command} after the session`);
    } else {
      const c = decode(session[first]);
      const field = source => c[nameOf(REGISTRY[76], source)];
      if (field('target_system') !== 1 || !['param5', 'param6', 'param7'].every(k => Number.isNaN(field(k))))
        fail(`end command: target ${field('target_system')}, params 5..7 ${field('param5')} ${field('param6')} ${field('param7')}`);
      const after = session.slice(first).filter(p => p.header.msgid === 84).length;
      if (after !== 0) fail(`${after} setpoints after the end command`);
    }
    const kinds = {};
    packets.forEach(p => { kinds[p.header.msgid] = (kinds[p.header.msgid] || 0) + 1; });
    console.log(`node-mavlink ${require(path.resolve(nodeDir, 'node_modules', 'node-mavlink', 'package.json')).version}: ` +
      `${packets.length} frames, ${splitter.validPackages} valid, ${splitter.invalidPackages} CRC errors, ` +
      `${setpoints} setpoints; by msgid ${JSON.stringify(kinds)}`);
    if (failures) { console.error(`${failures} failure(s)`); process.exit(1); }
  });
