// Reads an MCAP file with readers that are not ours (@mcap/core, @foxglove/omgidl-serialization,
// fzstd) and prints JSON: the file's channels with their message counts, and the decoded messages
// of the chosen topics.
//   node read_mcap.mjs FILE [--topic T]... [--first N]
// A file without a footer (a recorder that was killed) is read up to its last whole record; then
// "complete" is false. With a summary, its Statistics are checked against what was read.
import { readFileSync } from "node:fs";
import { McapStreamReader, McapIndexedReader } from "@mcap/core";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import { decompress } from "fzstd";

const args = process.argv.slice(2);
const file = args.shift();
const topics = new Set();
let first = Infinity;
while (args.length > 0) {
  const a = args.shift();
  if (a === "--topic") topics.add(args.shift());
  else if (a === "--first") first = Number(args.shift());
  else throw new Error(`unknown argument ${a}`);
}
const decompressHandlers = { zstd: (buffer, size) => decompress(buffer, new Uint8Array(Number(size))) };
const bytes = new Uint8Array(readFileSync(file));

const schemas = new Map();
const channels = new Map();
const readers = new Map();
const out = { file, complete: false, channels: [], messages: {} };
const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
stream.append(bytes);
let record;
let error = null;
try {
  while ((record = stream.nextRecord()) !== undefined) {
    if (record.type === "Schema") schemas.set(record.id, record);
    else if (record.type === "Channel") {
      if (channels.has(record.id)) continue;  // the summary section repeats them
      const schema = schemas.get(record.schemaId);
      channels.set(record.id, { ...record, count: 0, bytes: 0, schemaName: schema?.name });
      if (schema && schema.encoding === "omgidl")
        readers.set(record.id, new MessageReader(schema.name, parseIDL(new TextDecoder().decode(schema.data))));
    } else if (record.type === "Message") {
      const c = channels.get(record.channelId);
      c.count += 1;
      c.bytes += record.data.byteLength;
      if (topics.has(c.topic) || topics.has("*")) {
        const list = (out.messages[c.topic] ??= []);
        if (list.length < first)
          list.push({
            channel: record.channelId,
            sequence: record.sequence,
            log_time: record.logTime.toString(),
            publish_time: record.publishTime.toString(),
            message: readers.get(record.channelId).readMessage(record.data),
          });
      }
    } else if (record.type === "Footer") out.complete = true;
  }
} catch (e) {
  error = String(e);  // a truncated file ends in a partial record
}
out.done = stream.done();
if (error) out.error = error;
for (const c of channels.values())
  out.channels.push({ id: c.id, topic: c.topic, schema: c.schemaName, message_encoding: c.messageEncoding,
                      metadata: Object.fromEntries(c.metadata), count: c.count, bytes: c.bytes });
if (out.complete) {
  // The indexed reader goes by the summary (ChunkIndex, Statistics) alone.
  const readable = {
    size: async () => BigInt(bytes.byteLength),
    read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
  };
  const indexed = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const stats = indexed.statistics;
  out.statistics = { message_count: Number(stats.messageCount), chunk_count: stats.chunkCount,
                     channel_count: stats.channelCount,
                     channel_message_counts: Object.fromEntries([...stats.channelMessageCounts].map(([k, v]) => [k, Number(v)])) };
  let indexedCount = 0;
  for await (const _ of indexed.readMessages()) indexedCount += 1;
  out.indexed_message_count = indexedCount;
}
const replacer = (_k, v) => (typeof v === "bigint" ? v.toString() : ArrayBuffer.isView(v) ? Array.from(v) : v);
process.stdout.write(JSON.stringify(out, replacer) + "\n");
