#!/usr/bin/env node
// MAVLink interoperability test: our C++ codec against node-mavlink, an independent
// implementation (with mavlink-mappings, its message definitions generated from common.xml).
//
//   0. schema: every message's id, CRC_EXTRA, lengths and field list (names, offsets, types,
//      array lengths, extension flags) must equal mavlink-mappings' definitions.
//   A. our encoder -> node-mavlink: node's splitter (which checks the CRC with its own CRC_EXTRA
//      table) must find every frame we wrote; header and every field value must match what we
//      encoded, and node re-encoding the decoded message must give our bytes exactly.
//   B. node-mavlink's encoder -> our decoder: frames written by node (including truncated
//      SET_ATTITUDE_TARGET payloads), mixed with noise, a corrupted frame, a MAVLink v1 frame and a
//      message we do not know; our parser must deliver exactly the valid frames, field by field,
//      and count the rest by reason.
//   C. MAVLink 2 signing, both ways: every frame of A signed by our encoder must pass
//      node-mavlink's signature check (MavLinkPacketSignature.matches) with the key and fail with
//      another, carry our link id and strictly increasing timestamps near node's clock, and decode
//      to the same fields; frames node-mavlink signed (MavLinkProtocolV2.sign) must pass our parser
//      given the key, with their link id and timestamps, while a replayed one, one with a changed
//      signature byte, one signed with another key and an unsigned one are rejected and counted.
//   D. the TIMESYNC exchange, both ways, over UDP on loopback: node-mavlink acts as an autopilot
//      whose clock is ours shifted by a known amount; our tool (`timesync`) must estimate that
//      offset from node's answers, node's estimate from our answers must find it too, our answers
//      must echo node's requests exactly, and answers to no request of ours (a made-up one, a
//      replayed one) and a request addressed to another system must be ignored and counted.
// Exits 1 listing every disagreement.
//
// usage: node interop.cjs --tool PATH --modules DIR/node_modules --work DIR
'use strict';

const { spawnSync } = require('child_process');
const fs = require('fs');
const path = require('path');
const { Readable } = require('stream');

function arg(name) {
  const i = process.argv.indexOf(name);
  if (i < 0 || i + 1 >= process.argv.length) {
    console.error(`interop.cjs: missing ${name}`);
    process.exit(2);
  }
  return process.argv[i + 1];
}
const tool = arg('--tool');
const modules = arg('--modules');
const work = arg('--work');
fs.mkdirSync(work, { recursive: true });

const load = (name) => require(require.resolve(name, { paths: [path.dirname(modules)] }));
const mav = load('node-mavlink');
const { minimal, common, MavLinkProtocolV1, MavLinkProtocolV2, MavLinkPacketSplitter,
        MavLinkPacketParser, MSG_ID_MAGIC_NUMBER } = mav;
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };

const failures = [];
let checks = 0;
function check(ok, what) {
  ++checks;
  if (!ok) failures.push(what);
}

function runTool(...args) {
  const r = spawnSync(tool, args, { encoding: 'utf8', maxBuffer: 64 << 20 });
  if (r.status !== 0) {
    console.error(`${tool} ${args.join(' ')} failed (${r.status}): ${r.stderr}`);
    process.exit(1);
  }
  return JSON.parse(r.stdout);
}

// ---- value comparison (ours: JSON from the C++ tool; theirs: node-mavlink's JS values) ----
const baseType = (f) => f.type.replace('[]', '').replace('uint8_t_mavlink_version', 'uint8_t');

function ourScalar(v, type) {
  if (v === undefined || v === null) return undefined;
  if (type === 'float' || type === 'double') {
    if (v === 'NaN') return NaN;
    if (v === 'Infinity') return Infinity;
    if (v === '-Infinity') return -Infinity;
    return type === 'float' ? Math.fround(v) : v;
  }
  if (type === 'int64_t' || type === 'uint64_t') return BigInt(v);
  return v;
}
function sameScalar(a, b) {
  if (typeof a === 'number' && typeof b === 'number') {
    return (Number.isNaN(a) && Number.isNaN(b)) || Object.is(a, b);
  }
  return a === b;
}
function show(v) {
  if (typeof v === 'bigint') return `${v}n`;
  if (Array.isArray(v)) return `[${v.map(show).join(', ')}]`;
  if (typeof v === 'number' && Object.is(v, -0)) return '-0';
  return JSON.stringify(v) ?? String(v);
}
// Compares one field; `theirs` is a node-mavlink value, `ours` our JSON value.
function sameField(field, theirs, ours) {
  const t = baseType(field);
  if (field.type === 'char[]') return theirs === ours;
  if (field.type.endsWith('[]')) {
    if (!Array.isArray(theirs) || !Array.isArray(ours) || theirs.length !== ours.length) return false;
    return theirs.every((x, i) => sameScalar(x, ourScalar(ours[i], t)));
  }
  return sameScalar(theirs, ourScalar(ours, t));
}
// What node-mavlink puts on the wire for a value set in a script (unset = zero, short array padded).
function wireValue(field, v) {
  const t = baseType(field);
  const zero = (t === 'int64_t' || t === 'uint64_t') ? 0n : 0;
  const norm = (x) => (t === 'float' ? Math.fround(x) : x);
  if (field.type === 'char[]') return (v ?? '').slice(0, field.length);
  if (field.type.endsWith('[]')) {
    const a = Array.isArray(v) ? v : [];
    return Array.from({ length: field.length }, (_, i) => norm(i < a.length ? a[i] : zero));
  }
  return norm(v ?? zero);
}

// ---- 0. schema ----
const schema = runTool('schema');
for (const m of schema) {
  const clazz = REGISTRY[m.msgid];
  check(clazz !== undefined, `schema: node-mavlink does not know msgid ${m.msgid} (${m.name})`);
  if (!clazz) continue;
  check(clazz.MSG_NAME === m.name, `schema: msgid ${m.msgid} is ${clazz.MSG_NAME}, we call it ${m.name}`);
  check(clazz.MAGIC_NUMBER === m.crc_extra, `schema: ${m.name} CRC_EXTRA ours ${m.crc_extra}, theirs ${clazz.MAGIC_NUMBER}`);
  check(MSG_ID_MAGIC_NUMBER[m.msgid] === m.crc_extra, `schema: ${m.name} CRC_EXTRA not in the splitter's table`);
  check(clazz.PAYLOAD_LENGTH === m.length, `schema: ${m.name} length ours ${m.length}, theirs ${clazz.PAYLOAD_LENGTH}`);
  const base = clazz.FIELDS.filter((f) => !f.extension).reduce((n, f) => n + f.size * Math.max(1, f.length), 0);
  check(base === m.base_length, `schema: ${m.name} base length ours ${m.base_length}, theirs ${base}`);
  check(clazz.FIELDS.length === m.fields.length,
        `schema: ${m.name} has ${m.fields.length} fields, theirs ${clazz.FIELDS.length}`);
  clazz.FIELDS.forEach((f, i) => {
    const o = m.fields[i];
    if (!o) return;
    const count = f.type.endsWith('[]') ? f.length : 1;
    check(o.name === f.source && o.offset === f.offset && o.type === baseType(f) && o.count === count &&
          o.extension === f.extension,
          `schema: ${m.name} field ${i}: ours ${JSON.stringify(o)}, theirs ${f.source}@${f.offset} ${f.type}` +
          `[${count}] ext=${f.extension}`);
  });
}

// Splits and parses a byte stream with node-mavlink.
function nodeParse(bytes) {
  return new Promise((resolve, reject) => {
    const packets = [];
    const splitter = new MavLinkPacketSplitter();
    Readable.from([bytes]).pipe(splitter).pipe(new MavLinkPacketParser())
      .on('data', (p) => packets.push(p))
      .on('end', () => resolve({ packets, splitter }))
      .on('error', reject);
  });
}

async function partA() {
  const bin = path.join(work, 'ours.bin');
  const records = runTool('encode', bin);
  const bytes = fs.readFileSync(bin);
  const { packets, splitter } = await nodeParse(bytes);
  check(packets.length === records.length, `A: node found ${packets.length} frames, we wrote ${records.length}`);
  check(splitter.invalidPackages === 0 && splitter.unknownPackagesCount === 0,
        `A: node rejected frames (invalid ${splitter.invalidPackages}, unknown ${splitter.unknownPackagesCount})`);
  let reencoded = 0;
  // Sequence numbers are unique in this run: match by them, so that one lost frame is reported
  // as exactly that.
  const bySeq = new Map(packets.map((p) => [p.header.seq, p]));
  records.forEach((r, i) => {
    const p = bySeq.get(r.seq);
    check(p !== undefined, `A: frame ${i} (${r.name}, seq ${r.seq}) not found by node-mavlink`);
    if (!p) return;
    const where = `A: frame ${i} (${r.name}, seq ${r.seq})`;
    const h = p.header;
    check(h.msgid === r.msgid && h.seq === r.seq && h.sysid === r.sysid && h.compid === r.compid,
          `${where}: header ${h.msgid}/${h.seq}/${h.sysid}/${h.compid}`);
    check(h.payloadLength === r.payload_length, `${where}: payload length theirs ${h.payloadLength}, ours ${r.payload_length}`);
    const clazz = REGISTRY[h.msgid];
    const data = p.protocol.data(p.payload, clazz);
    for (const f of clazz.FIELDS) {
      check(sameField(f, data[f.name], r.fields[f.source]),
            `${where}: ${f.source} theirs ${show(data[f.name])}, ours ${show(r.fields[f.source])}`);
    }
    // node-mavlink re-encoding the same message must produce our bytes.
    const ours = bytes.subarray(r.offset, r.offset + r.length);
    const theirs = new MavLinkProtocolV2(r.sysid, r.compid).serialize(data, r.seq);
    if (r.payload_length === 1 && ours[10] === 0) {
      // All-zero payload: MAVLink keeps one byte (as we do); node-mavlink sends none.
      check(theirs[1] === 0, `${where}: expected node-mavlink to send an empty payload`);
    } else {
      check(Buffer.compare(ours, theirs) === 0,
            `${where}: bytes differ\n  ours   ${ours.toString('hex')}\n  theirs ${theirs.toString('hex')}`);
      ++reencoded;
    }
  });
  console.log(`A: ${records.length} frames from our encoder decoded by node-mavlink, ${reencoded} re-encoded byte-identically`);
}

async function partB() {
  const msgs = [];
  const add = (clazz, values, sysid = 1, compid = 1) => {
    const m = new clazz();
    Object.assign(m, values);
    msgs.push({ clazz, values, m, sysid, compid });
  };
  add(minimal.Heartbeat, { type: 2, autopilot: 12, baseMode: 157, customMode: ((4 << 24) | (6 << 16)) >>> 0,
                           systemStatus: 4, mavlinkVersion: 3 });
  // The truncated test vector: thrust, targets, type_mask and thrust_body all zero.
  add(common.SetAttitudeTarget, { timeBootMs: 5000, q: [1, 0, 0, 0], bodyRollRate: 0.1, bodyPitchRate: -0.2,
                                  bodyYawRate: 0.3, thrust: 0, targetSystem: 0, targetComponent: 0,
                                  typeMask: 0, thrustBody: [] }, 255, 190);
  add(common.SetAttitudeTarget, { timeBootMs: 5005, q: [1, 0, 0, 0], bodyRollRate: -1.25, bodyPitchRate: 0,
                                  bodyYawRate: 0, thrust: 0.55, targetSystem: 1, targetComponent: 1,
                                  typeMask: 128, thrustBody: [0, 0, 0] }, 255, 190);
  add(common.SetAttitudeTarget, { timeBootMs: 4294967295, q: [0.5, -0.5, 0.5, -0.5], bodyRollRate: 3.5,
                                  bodyPitchRate: -7.75, bodyYawRate: 1e-7, thrust: 1, targetSystem: 1,
                                  targetComponent: 1, typeMask: 7, thrustBody: [0.1, -0.2, 0.7] }, 255, 190);
  add(common.Odometry, { timeUsec: 18446744073709551615n, x: 1.5, y: -2.25, z: -1.0, q: [0.9238795, 0, 0, 0.3826834],
                         vx: 0.5, vy: -0.5, vz: 0.125, rollspeed: 0.01, pitchspeed: -0.02, yawspeed: 0.03,
                         poseCovariance: [NaN], velocityCovariance: [Infinity, -Infinity, -0],
                         frameId: 1, childFrameId: 12, resetCounter: 5, estimatorType: 2, quality: -1 });
  add(common.Odometry, { timeUsec: 123456789n, x: 1, q: [1, 0, 0, 0], frameId: 1, childFrameId: 1 });
  add(common.LocalPositionNed, { timeBootMs: 777, x: 1, y: 2, z: -3, vx: 0.1, vy: 0.2, vz: -0.3 });
  add(common.AttitudeQuaternion, { timeBootMs: 778, q1: 0.7071068, q2: 0, q3: 0, q4: 0.7071068,
                                   rollspeed: 0.1, pitchspeed: 0.2, yawspeed: 0.3, reprOffsetQ: [] });
  add(common.AttitudeQuaternion, { timeBootMs: 779, q1: 1, reprOffsetQ: [1, 0, 0, 0.25] });
  add(common.CommandLong, { _param1: 1, _param2: 6, _param7: NaN, command: 176, targetSystem: 1,
                            targetComponent: 1, confirmation: 0 }, 255, 190);
  add(common.CommandAck, { command: 176, result: 0 });
  add(common.CommandAck, { command: 400, result: 4, progress: 100, resultParam2: -123456, targetSystem: 255,
                           targetComponent: 190 });
  add(common.TimeSync, { tc1: 0n, ts1: 1700000000123456789n });
  add(common.TimeSync, { tc1: -9223372036854775808n, ts1: -1n, targetSystem: 255, targetComponent: 190 });
  add(common.StatusText, { severity: 6, text: 'PX4: offboard mode engaged' });
  add(common.StatusText, { severity: 2, text: '0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMN', id: 513, chunkSeq: 3 });
  add(minimal.Heartbeat, { type: 0, autopilot: 0, baseMode: 0, customMode: 0, systemStatus: 0, mavlinkVersion: 0 });

  const chunks = [];
  const sent = [];
  let seq = 250;  // wraps through 255 -> 0
  let garbage = 0;
  const noise = (n) => {
    const b = Buffer.alloc(n);
    for (let i = 0; i < n; ++i) b[i] = (i * 37 + 11) % 0xFD;  // never a magic byte
    garbage += n;
    chunks.push(b);
  };
  msgs.forEach((x, i) => {
    const frame = new MavLinkProtocolV2(x.sysid, x.compid).serialize(x.m, seq);
    sent.push({ ...x, seq, payloadLength: frame[1] });
    seq = (seq + 1) & 0xFF;
    if (i % 4 === 1) noise(7 + i);
    if (i === 5) {
      // A frame node-mavlink wrote, then corrupted: ours must drop it and carry on.
      const bad = Buffer.from(new MavLinkProtocolV2(1, 1).serialize(x.m, 99));
      bad[14] ^= 0x10;
      chunks.push(bad);
    }
    if (i === 7) chunks.push(new MavLinkProtocolV2(1, 1).serialize(new common.Attitude(), 98));  // unknown to us
    if (i === 9) {
      const hb = new minimal.Heartbeat();
      hb.type = 2;
      chunks.push(new MavLinkProtocolV1(1, 1).serialize(hb, 97));  // MAVLink v1
    }
    chunks.push(frame);
  });
  const bin = path.join(work, 'theirs.bin');
  fs.writeFileSync(bin, Buffer.concat(chunks));

  const sat = sent.filter((s) => s.clazz === common.SetAttitudeTarget).map((s) => s.payloadLength);
  check(sat[0] === 32, `B: the truncated SET_ATTITUDE_TARGET vector has ${sat[0]} payload bytes, expected 32`);
  check(sat[1] === 39 && sat[2] === 51, `B: SET_ATTITUDE_TARGET lengths ${sat}, expected 32, 39, 51`);
  check(sent[sent.length - 1].payloadLength === 0, 'B: the all-zero HEARTBEAT should be sent with an empty payload');

  const out = runTool('decode', bin);
  const st = out.stats;
  check(out.frames.length === sent.length, `B: we decoded ${out.frames.length} frames, node sent ${sent.length}`);
  check(st.bad_crc === 1, `B: bad_crc ${st.bad_crc}, expected 1 (the corrupted frame)`);
  check(st.unknown_message === 1, `B: unknown_message ${st.unknown_message}, expected 1 (ATTITUDE)`);
  check(st.v1_frames === 1, `B: v1_frames ${st.v1_frames}, expected 1`);
  check(st.unsupported_flags === 0, `B: unsupported_flags ${st.unsupported_flags}`);
  check(st.discarded_bytes >= garbage, `B: discarded ${st.discarded_bytes} bytes, at least ${garbage} were noise`);
  check(st.buffered === 0, `B: ${st.buffered} bytes left in our parser`);
  const bySeq = new Map(out.frames.map((f) => [f.seq, f]));
  sent.forEach((s, i) => {
    const f = bySeq.get(s.seq);
    check(f !== undefined, `B: frame ${i} (${s.clazz.MSG_NAME}, seq ${s.seq}) not delivered by our parser`);
    if (!f) return;
    const where = `B: frame ${i} (${s.clazz.MSG_NAME}, seq ${s.seq})`;
    check(f.msgid === s.clazz.MSG_ID && f.seq === s.seq && f.sysid === s.sysid && f.compid === s.compid,
          `${where}: header ours ${f.msgid}/${f.seq}/${f.sysid}/${f.compid}`);
    check(f.payload_length === s.payloadLength, `${where}: payload length ours ${f.payload_length}, theirs ${s.payloadLength}`);
    check(f.name === s.clazz.MSG_NAME, `${where}: we decoded it as ${f.name}`);
    for (const fld of s.clazz.FIELDS) {
      const theirs = wireValue(fld, s.values[fld.name]);
      check(fld.source in f.fields, `${where}: we have no field ${fld.source}`);
      check(sameField(fld, theirs, f.fields[fld.source]),
            `${where}: ${fld.source} theirs ${show(theirs)}, ours ${show(f.fields[fld.source])}`);
    }
  });
  console.log(`B: ${sent.length} frames from node-mavlink decoded by us (payload lengths ${sent.map((s) => s.payloadLength).join(' ')})`);
  console.log(`B: our parser stats ${JSON.stringify(st)}`);
}

async function partC() {
  // Test keys only.
  const keyHex = '000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f';
  const key = Buffer.from(keyHex, 'hex');
  const wrong = Buffer.from('ff0102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f', 'hex');
  const { MavLinkProtocolV2: P2 } = mav;
  const nodeNow = () => (Date.now() - P2.SIGNATURE_START_TIME) * 100;  // [10 us since 2015]

  // C1: our signed frames, checked by node-mavlink.
  const bin = path.join(work, 'ours_signed.bin');
  const t0 = nodeNow();
  const records = runTool('encode', bin, keyHex);
  const t1 = nodeNow();
  const { packets, splitter } = await nodeParse(fs.readFileSync(bin));
  check(packets.length === records.length, `C: node found ${packets.length} signed frames, we wrote ${records.length}`);
  check(splitter.invalidPackages === 0, `C: node rejected ${splitter.invalidPackages} of our signed frames`);
  const bySeq = new Map(packets.map((p) => [p.header.seq, p]));
  let last = -1;
  let verified = 0;
  records.forEach((r, i) => {
    const p = bySeq.get(r.seq);
    const where = `C: our signed frame ${i} (${r.name}, seq ${r.seq})`;
    check(p !== undefined, `${where} not found by node-mavlink`);
    if (!p) return;
    check(p.header.incompatibilityFlags === P2.IFLAG_SIGNED, `${where}: incompat_flags ${p.header.incompatibilityFlags}`);
    check(p.signature !== null, `${where}: node sees no signature`);
    if (!p.signature) return;
    check(p.signature.matches(key), `${where}: node-mavlink says the signature is wrong`);
    check(!p.signature.matches(wrong), `${where}: node-mavlink accepts it with another key`);
    check(p.signature.linkId === 3, `${where}: link id ${p.signature.linkId}`);
    const ts = p.signature.timestamp;
    check(ts > last, `${where}: timestamp ${ts} not after ${last}`);
    check(ts >= t0 - 100 && ts <= t1 + 100, `${where}: timestamp ${ts} outside node's clock [${t0}, ${t1}]`);
    last = ts;
    const clazz = REGISTRY[p.header.msgid];
    const data = p.protocol.data(p.payload, clazz);
    for (const f of clazz.FIELDS) {
      check(sameField(f, data[f.name], r.fields[f.source]),
            `${where}: ${f.source} theirs ${show(data[f.name])}, ours ${show(r.fields[f.source])}`);
    }
    ++verified;
  });
  console.log(`C: ${verified} of ${records.length} frames signed by us verified by node-mavlink (and refused with another key)`);

  // C2: node-mavlink's signed frames, checked by us.
  const signer = new P2(1, 1, P2.IFLAG_SIGNED);
  const hb = new minimal.Heartbeat();
  Object.assign(hb, { type: 2, autopilot: 12, baseMode: 157, customMode: 6 << 16, systemStatus: 4, mavlinkVersion: 3 });
  const ms = Date.now();
  const good = [];
  for (let i = 0; i < 5; ++i) good.push(signer.sign(signer.serialize(hb, i), 5, key, ms + i));
  const tampered = Buffer.from(signer.sign(signer.serialize(hb, 20), 5, key, ms + 20));
  tampered[tampered.length - 1] ^= 0x01;
  const otherKey = signer.sign(signer.serialize(hb, 21), 5, wrong, ms + 21);
  const unsigned = new P2(1, 1).serialize(hb, 22);
  const sys2 = new P2(2, 1, P2.IFLAG_SIGNED);
  const second = sys2.sign(sys2.serialize(hb, 23), 5, key, ms - 1000);  // its own stream, 1 s old
  const stream = [good[0], good[1], good[1], tampered, good[2], otherKey, unsigned, good[3], good[0],
                  second, good[4]];
  const cbin = path.join(work, 'theirs_signed.bin');
  fs.writeFileSync(cbin, Buffer.concat(stream));
  const out = runTool('decode', cbin, keyHex);
  const st = out.stats;
  check(out.frames.length === 6, `C: we accepted ${out.frames.length} of node's signed frames, expected 6`);
  const seqs = out.frames.map((f) => f.seq).join(',');
  check(seqs === '0,1,2,3,23,4', `C: accepted sequence numbers ${seqs}, expected 0,1,2,3,23,4`);
  out.frames.forEach((f) => {
    const i = f.seq === 23 ? -1000 : f.seq;
    check(f.link_id === 5 && f.timestamp === (ms + i - P2.SIGNATURE_START_TIME) * 100,
          `C: node's frame seq ${f.seq}: link ${f.link_id}, timestamp ${f.timestamp}`);
    check(f.name === 'HEARTBEAT' && f.fields.custom_mode === 6 << 16, `C: node's frame seq ${f.seq} decoded as ${f.name}`);
  });
  check(st.replayed === 2 && st.bad_signature === 2 && st.unsigned === 1 && st.bad_crc === 0,
        `C: our rejections ${JSON.stringify(st)}, expected 2 replayed, 2 bad signatures, 1 unsigned`);
  const nokey = runTool('decode', cbin).stats;
  check(nokey.frames === 1 && nokey.unsupported_flags === 10,
        `C: without a key we should take only the unsigned frame: ${JSON.stringify(nokey)}`);
  console.log(`C: node-mavlink's signed frames: ${out.frames.length} accepted by us; rejected ${JSON.stringify(st)}`);
}

// ---- D. TIMESYNC exchange over UDP ----
// node-mavlink is the autopilot (1/1), our tool the companion computer (255/190). Node's clock is
// CLOCK_MONOTONIC (process.hrtime on Linux, the tool's time base) shifted by NODE_SHIFT_NS, so
// the true offset, our time minus node's, is -NODE_SHIFT_NS.
async function partD() {
  const dgram = require('dgram');
  const { spawn } = require('child_process');
  const NODE_SYS = 1, NODE_COMP = 1, OUR_SYS = 255, OUR_COMP = 190;
  const NODE_SHIFT_NS = 3141592653n;  // node's clock runs 3.14 s ahead of ours
  const nodeClock = () => process.hrtime.bigint() + NODE_SHIFT_NS;
  const trueOffset = -NODE_SHIFT_NS;  // ours minus node's
  const TOLERANCE_NS = 1000000n;      // 1 ms
  const SECONDS = 3;
  const abs = (x) => (x < 0n ? -x : x);
  const ms = (ns) => (Number(ns) / 1e6).toFixed(3);
  const median = (xs) => {
    const s = [...xs].sort((a, b) => (a < b ? -1 : a > b ? 1 : 0));
    return s.length ? s[s.length >> 1] : undefined;
  };

  const sock = dgram.createSocket('udp4');
  await new Promise((resolve, reject) => {
    sock.once('error', reject);
    sock.bind(0, '127.0.0.1', () => { sock.off('error', reject); resolve(); });
  });
  const port = sock.address().port;
  const errors = [];
  sock.on('error', (e) => errors.push(String(e)));

  const proto = new MavLinkProtocolV2(NODE_SYS, NODE_COMP);
  let seq = 0;
  let peer = null;       // the tool's address, from its first datagram
  const sendBytes = (bytes) => sock.send(bytes, peer.port, peer.address);
  const sendMsg = (m) => {
    const bytes = proto.serialize(m, seq);
    seq = (seq + 1) & 0xFF;
    sendBytes(bytes);
    return bytes;
  };
  const timesync = (values) => Object.assign(new common.TimeSync(), values);

  const pending = new Map();   // ts1 of node's requests -> times answered
  let nodeRequests = 0;
  const ourRequests = [];      // {m, header, rx}
  const ourAnswers = [];       // {m, header, rx}
  const answerFrames = [];     // node's answers as sent, for the replay
  const answerDelays = [];     // node's rx -> tc1 [ns]
  let otherPackets = 0, otherSenders = 0;
  const injected = { bogus: null, replayed: null, foreignTs1: null };
  let requestTimer = null, injectTimer = null;

  const onPacket = (p, rx) => {
    if (p.header.msgid !== common.TimeSync.MSG_ID) { ++otherPackets; return; }
    const m = p.protocol.data(p.payload, common.TimeSync);
    if (m.tc1 === 0n) {
      ourRequests.push({ m, header: p.header, rx });
      const a = timesync({ tc1: nodeClock(), ts1: m.ts1, targetSystem: p.header.sysid,
                           targetComponent: p.header.compid });
      answerDelays.push(a.tc1 - rx);
      answerFrames.push(sendMsg(a));
    } else {
      ourAnswers.push({ m, header: p.header, rx });
    }
  };
  const startRequests = () => {
    const request = () => {
      const r = timesync({ tc1: 0n, ts1: nodeClock(), targetSystem: OUR_SYS, targetComponent: OUR_COMP });
      pending.set(r.ts1, 0);
      ++nodeRequests;
      sendMsg(r);
    };
    request();
    requestTimer = setInterval(request, 100);
    injectTimer = setTimeout(() => {
      // An answer to a request we never sent (1 ns after our latest one; tc1 1 s off), ...
      const last = ourRequests[ourRequests.length - 1].m.ts1;
      injected.bogus = timesync({ tc1: nodeClock() - 1000000000n, ts1: last + 1n, targetSystem: OUR_SYS,
                                  targetComponent: OUR_COMP });
      sendMsg(injected.bogus);
      // ... a second copy of an answer we already had, ...
      injected.replayed = answerFrames[answerFrames.length - 2];
      sendBytes(injected.replayed);
      // ... and a request addressed to another system.
      injected.foreignTs1 = nodeClock();
      sendMsg(timesync({ tc1: 0n, ts1: injected.foreignTs1, targetSystem: 42, targetComponent: 1 }));
    }, 1200);
  };
  // One splitter and parser for the whole exchange; each datagram (one frame from our tool) goes in
  // with its arrival time, which the parsed packet picks up in order.
  const splitter = new MavLinkPacketSplitter();
  const arrivals = [];
  splitter.pipe(new MavLinkPacketParser())
    .on('data', (p) => onPacket(p, arrivals.shift()))
    .on('error', (e) => errors.push(String(e)));
  let datagrams = 0;
  sock.on('message', (buf, rinfo) => {
    const rx = nodeClock();
    if (peer === null) {
      peer = { address: rinfo.address, port: rinfo.port };
      startRequests();
    } else if (rinfo.address !== peer.address || rinfo.port !== peer.port) {
      ++otherSenders;
      return;
    }
    ++datagrams;
    arrivals.push(rx);
    splitter.write(buf);
  });

  const t0 = nodeClock();
  const child = spawn(tool, ['timesync', '--port', String(port), '--seconds', String(SECONDS),
                             '--sysid', String(OUR_SYS), '--compid', String(OUR_COMP),
                             '--target-sysid', String(NODE_SYS), '--target-compid', String(NODE_COMP)]);
  let stdout = '', stderr = '';
  child.stdout.on('data', (d) => { stdout += d; });
  child.stderr.on('data', (d) => { stderr += d; });
  const status = await new Promise((resolve) => child.on('close', resolve));
  clearInterval(requestTimer);
  clearTimeout(injectTimer);
  await new Promise((resolve) => setTimeout(resolve, 100));  // datagrams still in flight
  sock.close();
  if (status !== 0) {
    console.error(`${tool} timesync failed (${status}): ${stderr}`);
    process.exit(1);
  }
  const out = JSON.parse(stdout);
  const st = out.stats;
  check(errors.length === 0, `D: node-side errors: ${errors.join('; ')}`);
  check(peer !== null && injected.bogus !== null, 'D: the exchange did not get going (no datagram from our tool, or no injection)');
  if (peer === null || injected.bogus === null) return;
  check(otherSenders === 0 && otherPackets === 0, `D: ${otherSenders} datagrams from elsewhere, ${otherPackets} non-TIMESYNC frames`);
  check(splitter.validPackages === datagrams && splitter.invalidPackages === 0 && splitter.unknownPackagesCount === 0 &&
        arrivals.length === 0,
        `D: node's splitter took ${splitter.validPackages} frames of ${datagrams} datagrams (invalid ` +
        `${splitter.invalidPackages}, unknown ${splitter.unknownPackagesCount}, ${arrivals.length} left)`);
  check(peer.port === out.link.local_port, `D: our tool sent from port ${peer.port}, says it is bound to ${out.link.local_port}`);

  // (a) our estimate, from node's answers.
  const ourOffset = BigInt(out.offset_ns);
  check(out.synced === true, `D: our tool is not synced (${JSON.stringify(st)})`);
  check(abs(ourOffset - trueOffset) <= TOLERANCE_NS,
        `D: our offset ${ourOffset} ns, the true one ${trueOffset} ns (off by ${ms(ourOffset - trueOffset)} ms)`);
  check(typeof out.rtt_s === 'number' && out.rtt_s > 0 && out.rtt_s < 0.02, `D: our round trip ${out.rtt_s} s`);
  check(st.samples >= 10 && st.outliers === 0 && st.resets === 0, `D: our filter ${JSON.stringify(st)}`);

  // Our requests: our clock now, to node's system, each answered by node.
  check(ourRequests.length === st.requests_sent, `D: node got ${ourRequests.length} requests, we sent ${st.requests_sent}`);
  ourRequests.forEach(({ m, header, rx }, i) => {
    const where = `D: our request ${i} (ts1 ${m.ts1})`;
    check(header.sysid === OUR_SYS && header.compid === OUR_COMP && m.targetSystem === NODE_SYS &&
          m.targetComponent === NODE_COMP,
          `${where}: from ${header.sysid}/${header.compid} to ${m.targetSystem}/${m.targetComponent}`);
    // ts1 is our clock at sending: after the tool was started, before node received it.
    check(m.ts1 + NODE_SHIFT_NS >= t0 && m.ts1 + NODE_SHIFT_NS <= rx,
          `${where}: not our clock between the start and node's reception`);
  });
  // Node's answers that reached our tool before it stopped (the last one may have been late).
  check(st.answers <= answerFrames.length && st.answers >= answerFrames.length - 1,
        `D: our tool took ${st.answers} answers, node sent ${answerFrames.length}`);

  // (b), (c) our answers: each echoes a request node sent, once, with tc1 our clock in between.
  const offsets = [], rtts = [];
  ourAnswers.forEach(({ m, header, rx }, i) => {
    const where = `D: our answer ${i} (ts1 ${m.ts1})`;
    check(pending.has(m.ts1), `${where}: echoes no ts1 node sent`);
    if (!pending.has(m.ts1)) return;
    pending.set(m.ts1, pending.get(m.ts1) + 1);
    check(pending.get(m.ts1) === 1, `${where}: answered twice`);
    check(m.tc1 > 0n, `${where}: tc1 ${m.tc1}`);
    check(header.sysid === OUR_SYS && header.compid === OUR_COMP && m.targetSystem === NODE_SYS &&
          m.targetComponent === NODE_COMP,
          `${where}: from ${header.sysid}/${header.compid} to ${m.targetSystem}/${m.targetComponent}`);
    // tc1 is our clock while node waited for the answer: the sample's error is within rtt / 2.
    check(m.tc1 + NODE_SHIFT_NS >= m.ts1 && m.tc1 + NODE_SHIFT_NS <= rx,
          `${where}: tc1 ${m.tc1} is not our clock between node's request and its answer's arrival`);
    offsets.push((m.ts1 + rx) / 2n - m.tc1);  // node's time minus ours
    rtts.push(rx - m.ts1);
  });
  check(ourAnswers.length === st.requests_answered && out.answers_sent === st.requests_answered,
        `D: node got ${ourAnswers.length} answers, we answered ${st.requests_answered} (sent ${out.answers_sent})`);
  check(ourAnswers.length >= nodeRequests - 1 && nodeRequests >= 10,
        `D: ${ourAnswers.length} of node's ${nodeRequests} requests answered`);
  const nodeOffset = median(offsets);
  check(nodeOffset !== undefined && abs(nodeOffset + trueOffset) <= TOLERANCE_NS,
        `D: node's offset from our answers ${nodeOffset} ns (median), the true one ${-trueOffset} ns`);

  // (d), (e) what our tool had to ignore.
  check(!ourAnswers.some(({ m }) => m.ts1 === injected.foreignTs1), 'D: we answered a request to system 42');
  check(st.unmatched === 2, `D: our tool counted ${st.unmatched} unmatched answers, expected 2 (a made-up one and a replay)`);
  check(st.foreign === 1, `D: our tool counted ${st.foreign} messages to other systems, expected 1`);
  check(out.send_errors === 0 && out.link.bad_crc === 0 && out.link.other_frames === 0 && out.link.from_others === 0,
        `D: our link ${JSON.stringify(out.link)}, send errors ${out.send_errors}`);

  console.log(`D: TIMESYNC over UDP for ${SECONDS} s, true offset (ours - node's) ${ms(trueOffset)} ms; ` +
              `ours: offset ${ms(ourOffset)} ms (error ${(Number(ourOffset - trueOffset) / 1e3).toFixed(1)} us), ` +
              `rtt ${(out.rtt_s * 1e3).toFixed(3)} ms (min ${(out.min_rtt_s * 1e3).toFixed(3)}), ` +
              `${st.samples} samples, ${out.link.rx_stamped} of ${out.link.datagrams} datagrams kernel-stamped`);
  console.log(`D: node's from our answers: offset ${ms(nodeOffset)} ms (error ${(Number(nodeOffset + trueOffset) / 1e3).toFixed(1)} us), ` +
              `median rtt ${ms(median(rtts))} ms, ${offsets.length} samples; node answered within ` +
              `${(Number(median(answerDelays)) / 1e3).toFixed(1)} us (median)`);
  console.log(`D: our timesync stats ${JSON.stringify(st)}`);
}

(async () => {
  const v = (n) => load(`${n}/package.json`).version;
  console.log(`peer: node-mavlink ${v('node-mavlink')}, mavlink-mappings ${v('mavlink-mappings')}, node ${process.version}`);
  await partA();
  await partB();
  await partC();
  await partD();
  if (failures.length) {
    console.error(`\n${failures.length} of ${checks} checks FAILED:`);
    for (const f of failures) console.error(`  - ${f}`);
    process.exit(1);
  }
  console.log(`all ${checks} checks passed`);
})().catch((e) => {
  console.error(e);
  process.exit(1);
});
