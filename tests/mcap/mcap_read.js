// mcap_read.js FILE [--dump-state]: reads an MCAP recording with Foxglove's own reader (@mcap/core), twice:
// through the index (McapIndexedReader: summary, chunk indexes, seeking) and front to back
// (McapStreamReader, every CRC checked). Each channel's schema is compiled with Ajv (a valid
// JSON Schema) and every message validated against it. Prints one JSON object for the test;
// --dump-state adds every /cube/state message (its log time and payload) as state_samples.
"use strict";
const fs = require("fs");
const path = require("path");
const modules = process.env.CUBED_NODE_MODULES;
const need = (name) => require(modules ? path.join(modules, name) : name);
const { McapIndexedReader, McapStreamReader } = need("@mcap/core");
const { FileHandleReadable } = need("@mcap/nodejs");
const zstd = need("@foxglove/wasm-zstd");
const lz4 = need("@foxglove/wasm-lz4");
const Ajv = need("ajv");

async function main() {
  const file = process.argv[2];
  const dump = process.argv.includes("--dump-state");
  await zstd.isLoaded;
  await lz4.isLoaded;
  const decompressHandlers = {
    zstd: (buffer, size) => zstd.decompress(buffer, Number(size)),
    lz4: (buffer, size) => lz4(buffer, Number(size)),
  };
  const out = { file, topics: {}, schemas: {}, invalid: [], indexed: {}, stream: {} };
  if (dump) out.state_samples = [];

  // 1. Through the index.
  const handle = await fs.promises.open(file, "r");
  const reader = await McapIndexedReader.Initialize({ readable: new FileHandleReadable(handle), decompressHandlers });
  const ajv = new Ajv({ allErrors: true, strict: false });
  const validators = new Map();
  for (const [id, channel] of reader.channelsById) {
    const schema = reader.schemasById.get(channel.schemaId);
    let ok = false, error = null;
    const text = new TextDecoder().decode(schema.data);
    try {
      validators.set(id, ajv.compile(JSON.parse(text)));
      ok = true;
    } catch (e) {
      error = String(e);
    }
    out.schemas[channel.topic] = { name: schema.name, encoding: schema.encoding, message_encoding: channel.messageEncoding,
      ok, error, text };
    out.topics[channel.topic] = { count: 0, first_log_time: null, last_log_time: null, seqs: [] };
  }
  const stats = reader.statistics;
  out.indexed.statistics = stats && {
    message_count: Number(stats.messageCount),
    chunk_count: stats.chunkCount,
    channel_count: stats.channelCount,
    metadata_count: stats.metadataCount,
    channel_message_counts: Object.fromEntries([...stats.channelMessageCounts].map(([id, n]) =>
      [reader.channelsById.get(id).topic, Number(n)])),
  };
  out.indexed.chunk_indexes = reader.chunkIndexes.length;
  out.indexed.compression = [...new Set(reader.chunkIndexes.map((c) => c.compression))];
  out.indexed.metadata = [];
  for await (const m of reader.readMetadata()) out.indexed.metadata.push({ name: m.name, metadata: Object.fromEntries(m.metadata) });
  let previous = -1n, backwards = 0;
  for await (const msg of reader.readMessages()) {
    const topic = reader.channelsById.get(msg.channelId).topic;
    const t = out.topics[topic];
    const payload = JSON.parse(new TextDecoder().decode(msg.data));
    if (!validators.get(msg.channelId)(payload))
      out.invalid.push({ topic, seq: msg.sequence, errors: validators.get(msg.channelId).errors.slice(0, 3) });
    if (msg.logTime < previous) ++backwards;
    previous = msg.logTime;
    ++t.count;
    if (t.first_log_time === null) t.first_log_time = msg.logTime.toString();
    t.last_log_time = msg.logTime.toString();
    if (topic === "/cube/state") {
      t.seqs.push(payload.sample_seq);
      if (dump) out.state_samples.push({ log_time: msg.logTime.toString(), sequence: msg.sequence, ...payload });
    }
  }
  out.indexed.out_of_order = backwards;
  // Seeking: the messages of the middle second alone, by the chunk index.
  if (stats && stats.messageCount > 0n) {
    const mid = (stats.messageStartTime + stats.messageEndTime) / 2n;
    let n = 0, outside = 0;
    for await (const msg of reader.readMessages({ startTime: mid, endTime: mid + 1_000_000_000n })) {
      ++n;
      if (msg.logTime < mid || msg.logTime > mid + 1_000_000_000n) ++outside;
    }
    out.indexed.seek = { messages: n, outside };
  }
  await handle.close();

  // 2. Front to back, CRCs checked.
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(new Uint8Array(fs.readFileSync(file)));
  const records = {};
  let messages = 0;
  for (let r; (r = stream.nextRecord()); ) {
    records[r.type] = (records[r.type] || 0) + 1;
    if (r.type === "Message") ++messages;
  }
  out.stream = { done: stream.done(), messages, records };

  // Summaries instead of the full sample numbers: the first, the last, and any gap.
  for (const t of Object.values(out.topics)) {
    const s = t.seqs;
    t.seq_first = s.length ? s[0] : null;
    t.seq_last = s.length ? s[s.length - 1] : null;
    t.seq_gaps = s.filter((v, i) => i > 0 && v !== s[i - 1] + 1).length;
    delete t.seqs;
  }
  console.log(JSON.stringify(out));
}

main().catch((e) => {
  console.error(`mcap_read.js: ${e && e.stack ? e.stack : e}`);
  process.exit(1);
});
