// Foxglove's own client library (@foxglove/ws-protocol, with the `ws` WebSocket) against
// cube-bridge. Usage:
//   node foxglove_client.js URL SECONDS CLIENTS STALLED OUT.json
// Opens CLIENTS connections; each subscribes to /cube/state, client 0 to every channel.
// Client STALLED (-1: none) stops reading its socket after its first second. Measures over
// SECONDS after a 1 s warm-up, then writes one JSON report per client to OUT.json.
"use strict";
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");
const fs = require("fs");

const [url, secondsText, clientsText, stalledText, outPath] = process.argv.slice(2);
const seconds = Number(secondsText);
const clients = Number(clientsText);
const stalled = Number(stalledText);
const decoder = new TextDecoder();
const warmupNs = 1_000_000_000n;
const started = process.hrtime.bigint();  // CLOCK_MONOTONIC, as the samples' times
const windowStart = started + warmupNs;
const windowEnd = windowStart + BigInt(Math.round(seconds * 1e9));

function percentile(sorted, p) {
  if (sorted.length === 0) return null;
  return sorted[Math.min(sorted.length - 1, Math.floor((p / 100) * sorted.length))];
}

function connect(index) {
  const r = {
    index, stalled: index === stalled, serverInfo: null, channels: [], subprotocol: null, errors: [],
    received: 0, inWindow: 0, firstSeq: null, lastSeq: null, gaps: 0, missed: 0, timestampMismatches: 0,
    delays: [], phi: {}, topics: {}, lastStatus: null, closed: false, lastPublishNs: null,
  };
  const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const topicOf = new Map();  // subscription id -> topic
  client.on("open", () => { r.subprotocol = ws.protocol; });
  client.on("error", (e) => r.errors.push(String(e && e.message ? e.message : e)));
  client.on("close", () => { r.closed = true; });
  client.on("serverInfo", (m) => { r.serverInfo = m; });
  client.on("advertise", (channels) => {
    for (const c of channels) {
      r.channels.push(c);
      if (c.topic === "/cube/state" || index === 0) topicOf.set(client.subscribe(c.id), c.topic);
    }
  });
  client.on("message", ({ subscriptionId, timestamp, data }) => {
    const now = process.hrtime.bigint();
    const topic = topicOf.get(subscriptionId);
    const m = JSON.parse(decoder.decode(data));
    r.topics[topic] = (r.topics[topic] || 0) + 1;
    if (topic === "/cube/status") r.lastStatus = m;
    if (topic !== "/cube/state") return;
    ++r.received;
    if (r.lastSeq !== null && m.sample_seq !== r.lastSeq + 1) {
      ++r.gaps;
      if (m.sample_seq > r.lastSeq) r.missed += m.sample_seq - r.lastSeq - 1;  // samples never received
    }
    if (r.firstSeq === null) r.firstSeq = m.sample_seq;
    r.lastSeq = m.sample_seq;
    r.lastPublishNs = BigInt(m.publish_time_ns);
    if (timestamp !== BigInt(m.edge_time_ns)) ++r.timestampMismatches;
    if (index === 0) r.phi[m.sample_seq] = m.phi_rad;
    if (now >= windowStart && now < windowEnd) {
      ++r.inWindow;
      r.delays.push(Number(now - BigInt(m.publish_time_ns)));
    }
    if (r.stalled && now >= started + warmupNs && ws._socket) ws._socket.pause();  // stop reading
  });
  return { r, ws };
}

const all = [];
for (let i = 0; i < clients; ++i) all.push(connect(i));
const totalMs = Number(warmupNs / 1_000_000n) + seconds * 1000;
setTimeout(() => {
  const end = process.hrtime.bigint();
  const reports = all.map(({ r, ws }) => {
    ws.terminate();
    // How far behind cubed the client is at its end: samples published but not delivered yet.
    const lagAtEndNs = r.lastPublishNs === null ? null : Number(end - r.lastPublishNs);
    const sorted = r.delays.slice().sort((a, b) => a - b);
    return {
      index: r.index, stalled: r.stalled, subprotocol: r.subprotocol, serverInfo: r.serverInfo,
      channels: r.channels, errors: r.errors, received: r.received, firstSeq: r.firstSeq, lastSeq: r.lastSeq,
      gaps: r.gaps, missed: r.missed, timestampMismatches: r.timestampMismatches, rateHz: r.inWindow / seconds,
      delayP50Ns: percentile(sorted, 50), delayP99Ns: percentile(sorted, 99), topics: r.topics,
      lastStatus: r.lastStatus, phi: r.phi, closedEarly: r.closed, lagAtEndNs,
    };
  });
  fs.writeFileSync(outPath, JSON.stringify(reports));
  process.exit(0);
}, totalMs);
