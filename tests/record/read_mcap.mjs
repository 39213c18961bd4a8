// Reads a Pendant recording with the official MCAP reader (npm @mcap/core) and decodes every message
// by the schema in its own file with @foxglove/omgidl-serialization (what Foxglove does with an
// `omgidl` schema and `cdr` messages). zstd chunks are decompressed by fzstd (a JavaScript zstd).
//
//   node read_mcap.mjs FILE [--stats RECORDER_STATS.json] [--truncated] [--killed-at-log-ns NS --max-loss-s S]
//                           [--window-ns FROM TO]
//
// Checks (exit 1 with the reasons; prints a JSON summary either way):
//  - complete file: McapIndexedReader opens it through the summary (summary CRC, chunk indexes,
//    statistics) and reads every message; the stream reader (McapStreamReader, CRCs checked) reads
//    the same messages from the start; per-channel counts equal the Statistics record's and, with
//    --stats, the recorder's own `written` counts;
//  - --truncated (a file cut by SIGKILL: no summary, no footer): McapIndexedReader refuses it, the
//    stream reader reads every complete record up to the cut without an error, and with
//    --killed-at-log-ns the last message is at most --max-loss-s before the kill;
//  - every message decodes by its channel's schema, every number in it is finite, log times never
//    decrease within a channel, and each message's publish_time equals its decoded header.timestamp.
// --window-ns (CLOCK_MONOTONIC ns, the headers' clock) adds `window` to the summary, inside and
// outside [FROM, TO] by publish time, both from the first MotorThrusts that follows a command
// (zero_reason ZERO_NONE, 0: the loop is armed and live) on: attitude samples, the fraction of them
// some MotorThrusts names as its source (header.source_seq: one command per attitude sample), the
// longest gap between two MotorThrusts and their end-to-end latency (header.timestamp -
// header.upstream_published[0]). Measures only; the caller judges.
import fs from "node:fs";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import { decompress } from "fzstd";

const args = process.argv.slice(2);
const file = args[0];
const opt = (name) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : undefined;
};
const truncated = args.includes("--truncated");
const failures = [];
const fail = (msg) => {
  if (failures.length < 20) failures.push(msg);
};
const decompressHandlers = {
  zstd: (buf, size) => decompress(buf, new Uint8Array(Number(size))),
};

function allFinite(v, path, out) {
  if (typeof v === "number") {
    if (!Number.isFinite(v)) out.push(path);
  } else if (typeof v === "bigint" || typeof v === "boolean" || typeof v === "string") {
    // integers, flags and text are finite by construction
  } else if (ArrayBuffer.isView(v) || Array.isArray(v)) {
    for (let i = 0; i < v.length; ++i) allFinite(v[i], `${path}[${i}]`, out);
  } else if (v && typeof v === "object") {
    for (const [k, x] of Object.entries(v)) allFinite(x, path ? `${path}.${k}` : k, out);
  }
}

class Checker {
  constructor(loop) {
    this.loop = loop; // a Window to fill, or undefined
    this.readers = new Map(); // channel id -> {topic, reader}
    this.counts = {};
    this.lastLog = new Map();
    this.lastLogTime = 0n;
  }
  channel(ch, schema) {
    if (this.readers.has(ch.id)) return;
    if (schema.encoding !== "omgidl" || ch.messageEncoding !== "cdr") {
      fail(`${ch.topic}: schema encoding ${schema.encoding}, message encoding ${ch.messageEncoding}`);
    }
    const text = new TextDecoder().decode(schema.data);
    const reader = new MessageReader(schema.name, parseIDL(text));
    this.readers.set(ch.id, { topic: ch.topic, reader });
    this.counts[ch.topic] = 0;
  }
  message(m) {
    const r = this.readers.get(m.channelId);
    if (!r) return fail(`message on unknown channel ${m.channelId}`);
    let value;
    try {
      value = r.reader.readMessage(m.data);
    } catch (e) {
      return fail(`${r.topic}: decode failed: ${e.message}`);
    }
    const bad = [];
    allFinite(value, "", bad);
    if (bad.length) fail(`${r.topic} seq ${m.sequence}: non-finite ${bad.slice(0, 3).join(", ")}`);
    const prev = this.lastLog.get(m.channelId);
    if (prev !== undefined && m.logTime < prev) fail(`${r.topic}: log time went back at seq ${m.sequence}`);
    this.lastLog.set(m.channelId, m.logTime);
    if (m.logTime > this.lastLogTime) this.lastLogTime = m.logTime;
    if (value.header && BigInt(value.header.timestamp) !== m.publishTime) {
      fail(`${r.topic} seq ${m.sequence}: publish_time ${m.publishTime} != header.timestamp ${value.header.timestamp}`);
    }
    this.counts[r.topic] += 1;
    if (this.loop) this.loop.add(r.topic, m.publishTime, value);
  }
}

// The loop inside and outside a time window (--window-ns).
class Window {
  constructor(from, to) {
    this.from = from;
    this.to = to;
    this.attitude = { inside: [], outside: [] }; // {t, seq}
    this.thrusts = { inside: [], outside: [] }; // {t, source, latency_us}
    this.live = undefined; // publish time of the first MotorThrusts following a command
  }
  part(t) {
    return t >= this.from && t <= this.to ? "inside" : "outside";
  }
  add(topic, t, v) {
    if (topic === "pendant/sensors/attitude") {
      this.attitude[this.part(t)].push({ t, seq: BigInt(v.header.seq) });
    }
    if (topic !== "pendant/actuation/thrusts") return;
    if (v.zero_reason === 0 && (this.live === undefined || t < this.live)) this.live = t;
    const h = v.header;
    const up = BigInt(h.upstream_published[0]);
    this.thrusts[this.part(t)].push({
      t,
      source: BigInt(h.source_seq),
      latency_us: h.upstream_count > 0 && up > 0n && t >= up ? Number(t - up) * 1e-3 : undefined,
    });
  }
  summary() {
    const sources = new Set([...this.thrusts.inside, ...this.thrusts.outside].map((x) => x.source));
    const live = this.live ?? -1n; // never live: nothing counts
    const out = { live_from_ns: this.live === undefined ? null : String(this.live) };
    for (const part of ["inside", "outside"]) {
      const att = this.attitude[part].filter((x) => live >= 0n && x.t >= live).map((x) => x.seq);
      const th = this.thrusts[part].filter((x) => live >= 0n && x.t >= live);
      let gap = 0n;
      for (let i = 1; i < th.length; ++i) {
        const straddles = th[i - 1].t < this.from && th[i].t > this.to; // the window lies between
        if (!straddles && th[i].t - th[i - 1].t > gap) gap = th[i].t - th[i - 1].t;
      }
      const lat = th.map((x) => x.latency_us).filter((x) => x !== undefined).sort((a, b) => a - b);
      // core/metrics/percentile.hpp's definition: linear between the closest ranks
      const q = (p) => {
        if (!lat.length) return null;
        const r = p * (lat.length - 1);
        const lo = Math.floor(r);
        return lat[lo] + (r - lo) * (lat[Math.min(lo + 1, lat.length - 1)] - lat[lo]);
      };
      out[part] = {
        attitude: att.length,
        thrusts: th.length,
        commanded_fraction: att.length ? att.filter((s) => sources.has(s)).length / att.length : null,
        max_thrust_gap_ms: Number(gap) * 1e-6,
        latency_p50_us: q(0.5),
        latency_p99_us: q(0.99),
      };
    }
    return out;
  }
}
const windowAt = args.indexOf("--window-ns");
const loopWindow =
  windowAt >= 0 ? new Window(BigInt(args[windowAt + 1]), BigInt(args[windowAt + 2])) : undefined;

function streamRead(bytes) {
  const c = new Checker(loopWindow);
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(bytes);
  const schemas = new Map();
  const channels = new Map();
  let footer = false;
  for (let rec; (rec = stream.nextRecord()); ) {
    if (rec.type === "Schema") schemas.set(rec.id, rec);
    else if (rec.type === "Channel") {
      channels.set(rec.id, rec);
      c.channel(rec, schemas.get(rec.schemaId));
    } else if (rec.type === "Message") c.message(rec);
    else if (rec.type === "Footer") footer = true;
  }
  return { checker: c, footer, done: stream.done(), remaining: stream.bytesRemaining() };
}

async function main() {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const summary = { file, bytes: bytes.length, truncated };
  let stream;
  try {
    stream = streamRead(bytes);
  } catch (e) {
    fail(`McapStreamReader: ${e.message}`);
    console.log(JSON.stringify({ ...summary, failures }, null, 2));
    process.exit(1);
  }
  summary.stream_counts = stream.checker.counts;
  if (loopWindow) summary.window = loopWindow.summary();
  summary.stream_footer = stream.footer;
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  if (!truncated) {
    if (!stream.footer || !stream.done) fail("stream reader: no footer or bytes left over");
    const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
    const c = new Checker();
    for (const ch of reader.channelsById.values()) c.channel(ch, reader.schemasById.get(ch.schemaId));
    for await (const m of reader.readMessages({ validateCrcs: true })) c.message(m);
    summary.indexed_counts = c.counts;
    summary.chunks = reader.chunkIndexes.length;
    const stats = reader.statistics;
    if (!stats) fail("no Statistics record");
    for (const ch of reader.channelsById.values()) {
      const n = c.counts[ch.topic];
      if (n !== stream.checker.counts[ch.topic]) fail(`${ch.topic}: indexed ${n} != stream ${stream.checker.counts[ch.topic]}`);
      if (stats && Number(stats.channelMessageCounts.get(ch.id) ?? 0n) !== n) {
        fail(`${ch.topic}: Statistics says ${stats.channelMessageCounts.get(ch.id)}, read ${n}`);
      }
    }
    const statsFile = opt("--stats");
    if (statsFile) {
      const rec = JSON.parse(fs.readFileSync(statsFile, "utf8"));
      for (const [topic, s] of Object.entries(rec.channels)) {
        if ((c.counts[topic] ?? 0) !== s.written) fail(`${topic}: read ${c.counts[topic]}, recorder wrote ${s.written}`);
      }
    }
  } else {
    let refused = false;
    try {
      await McapIndexedReader.Initialize({ readable, decompressHandlers });
    } catch {
      refused = true;
    }
    summary.indexed_refused = refused;
    if (!refused) fail("McapIndexedReader opened a file without footer");
    if (stream.footer) fail("a truncated file with a footer");
    const killed = opt("--killed-at-log-ns");
    if (killed) {
      const loss = Number(BigInt(killed) - stream.checker.lastLogTime) * 1e-9;
      summary.loss_s = loss;
      if (loss > Number(opt("--max-loss-s") ?? "1")) fail(`last message ${loss.toFixed(3)} s before the kill`);
    }
  }
  const total = Object.values(stream.checker.counts).reduce((a, b) => a + b, 0);
  summary.messages = total;
  if (total === 0) fail("no messages");
  summary.failures = failures;
  console.log(JSON.stringify(summary, null, 2));
  process.exit(failures.length ? 1 : 0);
}

main().catch((e) => {
  console.error(e);
  process.exit(1);
});
