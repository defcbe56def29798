// An independent MCAP implementation (@mcap/core with @mcap/support's decompressors) and ROS 2
// CDR (@foxglove/rosmsg2-serialization, the definitions parsed from the file's own schemas)
// against proprio's ROS 2 bags (tests/ros2/bag2_test.cpp).
//
//   node mcap.mjs read FILE.mcap OUT.json
//     Reads FILE through its summary and indexes (McapIndexedReader) and decodes every message;
//     writes {profile, topics: {topic: {type, encoding, messages: [values...]}}}.
//   node mcap.mjs copy IN.mcap OUT.mcap zstd|none
//     Decodes every message of IN and writes it again, serialized by foxglove, into a new MCAP
//     file written by @mcap/core (chunked, with its indexes and summary).
import fs from "node:fs/promises";
import { McapIndexedReader, McapWriter } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";
import { parse } from "@foxglove/rosmsg";
import { MessageReader, MessageWriter } from "@foxglove/rosmsg2-serialization";
import zstd from "@foxglove/wasm-zstd";

async function open(path) {
  const handle = await fs.open(path, "r");
  const size = BigInt((await handle.stat()).size);
  const readable = {
    size: async () => size,
    read: async (offset, length) => {
      const buf = new Uint8Array(Number(length));
      await handle.read(buf, 0, Number(length), Number(offset));
      return buf;
    },
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers: await loadDecompressHandlers() });
  return { reader, handle };
}

const plain = (v) => {
  if (typeof v === "bigint") return v.toString();
  if (ArrayBuffer.isView(v)) return Array.from(v, plain);
  if (Array.isArray(v)) return v.map(plain);
  if (v && typeof v === "object") return Object.fromEntries(Object.entries(v).map(([k, x]) => [k, plain(x)]));
  return v;
};

async function read(path, out) {
  const { reader, handle } = await open(path);
  const topics = {};
  const codecs = new Map();
  for await (const m of reader.readMessages()) {
    const ch = reader.channelsById.get(m.channelId);
    const schema = reader.schemasById.get(ch.schemaId);
    if (!codecs.has(ch.id)) {
      if (schema.encoding !== "ros2msg") throw new Error(`schema ${schema.name}: encoding ${schema.encoding}`);
      codecs.set(ch.id, new MessageReader(parse(new TextDecoder().decode(schema.data), { ros2: true })));
      topics[ch.topic] = { type: schema.name, encoding: ch.messageEncoding, messages: [] };
    }
    const values = plain(codecs.get(ch.id).readMessage(m.data));
    topics[ch.topic].messages.push({ log_time: m.logTime.toString(), values });
  }
  await handle.close();
  await fs.writeFile(out, JSON.stringify({ profile: reader.header.profile, topics }));
  console.log(`mcap.mjs: ${path}: ${Object.entries(topics).map(([t, v]) => `${t} ${v.messages.length}`).join(", ")}`);
}

async function copy(path, out, compression) {
  const { reader, handle } = await open(path);
  await zstd.isLoaded;
  const chunks = [];
  let position = 0n;
  const writable = { position: () => position, write: async (buf) => { chunks.push(Buffer.from(buf)); position += BigInt(buf.byteLength); } };
  const writer = new McapWriter({
    writable,
    chunkSize: 256 * 1024,
    compressChunk: compression === "zstd" ? (data) => ({ compression: "zstd", compressedData: zstd.compress(data) }) : undefined,
  });
  await writer.start({ profile: "ros2", library: "mcap.mjs (@mcap/core)" });
  const schemaIds = new Map(), channelIds = new Map(), codecs = new Map();
  let n = 0;
  for await (const m of reader.readMessages()) {
    const ch = reader.channelsById.get(m.channelId);
    if (!channelIds.has(ch.id)) {
      const schema = reader.schemasById.get(ch.schemaId);
      if (!schemaIds.has(schema.id))
        schemaIds.set(schema.id, await writer.registerSchema({ name: schema.name, encoding: schema.encoding, data: schema.data }));
      channelIds.set(ch.id, await writer.registerChannel({ topic: ch.topic, schemaId: schemaIds.get(schema.id), messageEncoding: "cdr", metadata: new Map() }));
      const defs = parse(new TextDecoder().decode(schema.data), { ros2: true });
      codecs.set(ch.id, { reader: new MessageReader(defs), writer: new MessageWriter(defs) });
    }
    const c = codecs.get(ch.id);
    const data = c.writer.writeMessage(c.reader.readMessage(m.data));
    await writer.addMessage({ channelId: channelIds.get(ch.id), sequence: ++n, logTime: m.logTime, publishTime: m.publishTime, data });
  }
  await writer.end();
  await handle.close();
  await fs.writeFile(out, Buffer.concat(chunks));
  console.log(`mcap.mjs: ${n} messages copied to ${out} (${compression})`);
}

const [mode, a, b, c] = process.argv.slice(2);
try {
  if (mode === "read") await read(a, b);
  else if (mode === "copy") await copy(a, b, c);
  else throw new Error("usage: mcap.mjs read FILE.mcap OUT.json | copy IN.mcap OUT.mcap zstd|none");
} catch (e) {
  console.error(`mcap.mjs: ${e.message}`);
  process.exitCode = 1;
}
