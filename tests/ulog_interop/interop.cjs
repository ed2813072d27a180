// ULog interoperability: every sample log read by supertwist::ulog (ulog_interop_tool) and by an
// independent reader, the npm package @foxglove/ulog; the two must agree on the header, the
// topic instances, the number of messages of each, the sum of every numeric field of each topic
// over the log, every parameter's final value (or its default's, where @foxglove/ulog keeps that), the info values and the number of logged strings.
//   node interop.cjs --tool PATH --modules DIR --data DIR
// Exit 0: all agree; 1: a difference (each printed); 77: the data folder is absent (skipped).
"use strict";
const { execFileSync } = require("child_process");
const fs = require("fs");
const path = require("path");

const args = {};
for (let i = 2; i + 1 < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, "")] = process.argv[i + 1];
const files = ["sample.ulg", "sample_logging_tagged_and_default_params.ulg", "sample_px4_events.ulg"];
if (!fs.existsSync(args.data)) {
  console.log(`ulog interop: ${args.data} absent, skipped`);
  process.exit(77);
}
const { ULog } = require(path.join(args.modules, "@foxglove/ulog"));
const { FileReader } = require(path.join(args.modules, "@foxglove/ulog/node"));

function flatten(value, prefix, out) {
  if (value === null || value === undefined) return;
  if (typeof value === "string") return;  // char arrays: not summed
  if (typeof value === "bigint") { out.set(prefix, Number(value)); return; }
  if (typeof value === "number") { out.set(prefix, value); return; }
  if (typeof value === "boolean") { out.set(prefix, value ? 1 : 0); return; }
  if (Array.isArray(value) || ArrayBuffer.isView(value)) {
    for (let i = 0; i < value.length; i++) flatten(value[i], `${prefix}[${i}]`, out);
    return;
  }
  for (const [k, v] of Object.entries(value)) {
    if (k.startsWith("_padding")) continue;
    flatten(v, prefix ? `${prefix}.${k}` : k, out);
  }
}

function same(a, b) {
  if (typeof a === "string" || typeof b === "string") return String(a) === String(b);
  if (a === b) return true;
  return Math.abs(a - b) <= 1e-12 * Math.max(Math.abs(a), Math.abs(b));
}
function asNumber(v) {
  if (v === "nan") return NaN;
  if (v === "inf") return Infinity;
  if (v === "-inf") return -Infinity;
  return v;
}
function sameNumber(a, b) {
  a = asNumber(a);
  if (Number.isNaN(a) && Number.isNaN(b)) return true;
  return same(a, b);
}

async function peer(file) {
  const reader = new FileReader(file);
  const log = new ULog(reader);
  await log.open();
  const h = log.header;
  const keys = new Map();
  const topics = new Map();
  for (const [id, sub] of log.subscriptions) {
    const key = `${sub.name}/${sub.multiId}`;
    keys.set(id, key);
    topics.set(key, { count: 0, sums: new Map() });
  }
  let logs = 0;
  for await (const m of log.readMessages()) {
    if (m.type === 68 /* 'D' */) {
      const t = topics.get(keys.get(m.msgId));
      t.count++;
      const leaves = new Map();
      flatten(m.value, "", leaves);
      for (const [p, v] of leaves) t.sums.set(p, (t.sums.get(p) ?? 0) + v);
    } else if (m.type === 76 || m.type === 67) {
      logs++;
    }
  }
  await reader.close();
  return { version: h.version, timestamp: String(h.timestamp), topics, parameters: h.parameters, info: h.information, logs };
}

(async () => {
  let failures = 0;
  const fail = (f, what) => { failures++; console.log(`MISMATCH ${f}: ${what}`); };
  for (const f of files) {
    const file = path.join(args.data, f);
    const ours = JSON.parse(execFileSync(args.tool, [file], { encoding: "utf8", maxBuffer: 1 << 28 }));
    const theirs = await peer(file);
    if (ours.truncated) fail(f, "supertwist reads it as truncated");
    if (ours.version !== theirs.version) fail(f, `version ${ours.version} vs ${theirs.version}`);
    if (ours.timestamp !== theirs.timestamp) fail(f, `timestamp ${ours.timestamp} vs ${theirs.timestamp}`);
    if (ours.logs !== theirs.logs) fail(f, `logged strings ${ours.logs} vs ${theirs.logs}`);
    const ourTopics = Object.keys(ours.topics);
    if (ourTopics.length !== theirs.topics.size) fail(f, `topic instances ${ourTopics.length} vs ${theirs.topics.size}`);
    let messages = 0, sums = 0;
    for (const [key, t] of theirs.topics) {
      const o = ours.topics[key];
      if (!o) { fail(f, `topic ${key} only in @foxglove/ulog`); continue; }
      if (o.count !== t.count) fail(f, `${key}: ${o.count} messages vs ${t.count}`);
      messages += t.count;
      const ourPaths = Object.keys(o.sums);
      if (t.count > 0 && ourPaths.length !== t.sums.size) fail(f, `${key}: ${ourPaths.length} numeric fields vs ${t.sums.size}`);
      for (const [p, v] of t.sums) {
        if (!(p in o.sums)) { fail(f, `${key}.${p} only in @foxglove/ulog`); continue; }
        if (!sameNumber(o.sums[p], v)) fail(f, `${key}.${p}: sum ${o.sums[p]} vs ${v}`);
        sums++;
      }
    }
    const ourParams = Object.keys(ours.parameters);
    if (ourParams.length !== theirs.parameters.size) fail(f, `parameters ${ourParams.length} vs ${theirs.parameters.size}`);
    // @foxglove/ulog keeps one value per name: a default parameter 'Q' replaces the 'P' value
    // (defaultTypes != 0); compare each with the same kind of ours.
    let defaults = 0;
    for (const [name, entry] of theirs.parameters) {
      const mine = entry.defaultTypes ? ours.defaults[name] : ours.parameters[name];
      if (entry.defaultTypes) defaults++;
      if (mine === undefined || !sameNumber(mine, entry.value)) fail(f, `parameter ${name} (default types ${entry.defaultTypes}): ${mine} vs ${entry.value}`);
    }
    let infos = 0;
    for (const [name, v] of theirs.info) {
      if (name.includes(" ")) continue;  // @foxglove/ulog keeps multi-info under its typed key
      if (!(name in ours.info)) { fail(f, `info ${name} only in @foxglove/ulog`); continue; }
      if (Array.isArray(v) || ours.info[name] === null) continue;
      const theirsValue = typeof v === "bigint" ? Number(v) : v;
      if (!sameNumber(ours.info[name], theirsValue)) fail(f, `info ${name}: ${ours.info[name]} vs ${theirsValue}`);
      infos++;
    }
    console.log(`${f}: ${theirs.topics.size} topic instances, ${messages} data messages, ${sums} field sums, ` +
                `${theirs.parameters.size} parameters (${defaults} by their default), ${infos} info values, ${theirs.logs} logged strings agree`);
  }
  if (failures) { console.log(`ulog interop: ${failures} mismatches`); process.exit(1); }
  console.log("ulog interop: supertwist::ulog and @foxglove/ulog agree on every sample log");
})().catch((e) => { console.log(`ulog interop: ${e.stack || e}`); process.exit(1); });
