// Reads an MCAP file with the reference implementations (@mcap/core's McapStreamReader; the ros2msg
// schemas parsed by @foxglove/rosmsg and the CDR messages decoded by @foxglove/rosmsg2-serialization)
// and prints two lines of JSON:
//   1. header, topics (sorted by name) with their schema, encodings and message counts, the number of
//      messages, the summary's Statistics, and whether DataEnd and the Footer were seen;
//   2. per topic, how many messages decoded, how many of them @foxglove/rosmsg2-serialization's
//      MessageWriter encodes back to exactly the bytes of the file ("identical": our CDR layout is the
//      reference's, padding included), and the first message decoded (arrays of more than 4 elements
//      as {length, first, last}).
// Exits non-zero (with the reason on stderr) when a reader refuses the file or a message.
// Usage: node read.mjs FILE.mcap       (tests/hal/test_mcap_writer.cpp runs it)
import { readFileSync } from "node:fs";
import { McapStreamReader } from "@mcap/core";
import { parse } from "@foxglove/rosmsg";
import { MessageReader, MessageWriter } from "@foxglove/rosmsg2-serialization";

const path = process.argv[2];
if (!path) {
  console.error("usage: node read.mjs FILE.mcap");
  process.exit(2);
}

const reader = new McapStreamReader({ validateCrcs: true });
reader.append(new Uint8Array(readFileSync(path)));

const schemas = new Map();
const channels = new Map();
const counts = new Map();
const decoders = new Map(); // channel id -> { reader: MessageReader, writer: MessageWriter }
const decoded = new Map(); // topic -> { count, first }
let header = null;
let messages = 0;
let statistics = null;
let dataEnd = false;
let footer = false;
for (let record; (record = reader.nextRecord()); ) {
  switch (record.type) {
    case "Header":
      header = { profile: record.profile, library: record.library };
      break;
    case "Schema":
      schemas.set(record.id, record);
      break;
    case "Channel":
      channels.set(record.id, record);
      break;
    case "Message":
      messages += 1;
      counts.set(record.channelId, (counts.get(record.channelId) ?? 0) + 1);
      decode(record);
      break;
    case "DataEnd":
      dataEnd = true;
      break;
    case "Statistics":
      statistics = {
        messages: Number(record.messageCount),
        schemas: record.schemaCount,
        channels: record.channelCount,
        start_ns: record.messageStartTime.toString(),
        end_ns: record.messageEndTime.toString(),
      };
      break;
    case "Footer":
      footer = true;
      break;
    default:
      break;
  }
}

// Small JSON for a decoded message: long arrays shortened, bigints as strings.
function brief(value) {
  if (ArrayBuffer.isView(value) || Array.isArray(value)) {
    const a = Array.from(value, brief);
    return a.length > 4 ? { length: a.length, first: a[0], last: a[a.length - 1] } : a;
  }
  if (typeof value === "bigint") return value.toString();
  if (value !== null && typeof value === "object") {
    return Object.fromEntries(Object.entries(value).map(([k, v]) => [k, brief(v)]));
  }
  return value;
}

function sameBytes(a, b) {
  if (a.length !== b.length) return false;
  for (let i = 0; i < a.length; i += 1) if (a[i] !== b[i]) return false;
  return true;
}

function decode(message) {
  const channel = channels.get(message.channelId);
  const schema = schemas.get(channel.schemaId);
  if (channel.messageEncoding !== "cdr" || schema?.encoding !== "ros2msg") return;
  let codec = decoders.get(channel.id);
  if (!codec) {
    const definitions = parse(new TextDecoder().decode(schema.data), { ros2: true });
    codec = { reader: new MessageReader(definitions), writer: new MessageWriter(definitions) };
    decoders.set(channel.id, codec);
  }
  const value = codec.reader.readMessage(message.data);
  const entry = decoded.get(channel.topic) ?? { count: 0, identical: 0, first: brief(value) };
  entry.count += 1;
  if (sameBytes(codec.writer.writeMessage(value), message.data)) entry.identical += 1;
  decoded.set(channel.topic, entry);
}

const topics = [...channels.values()]
  .map((c) => ({
    name: c.topic,
    type: c.schemaId === 0 ? "" : schemas.get(c.schemaId)?.name ?? "?",
    schema_encoding: c.schemaId === 0 ? "" : schemas.get(c.schemaId)?.encoding ?? "?",
    message_encoding: c.messageEncoding,
    count: counts.get(c.id) ?? 0,
  }))
  .sort((a, b) => (a.name < b.name ? -1 : a.name > b.name ? 1 : 0));

console.log(
  JSON.stringify({ header, topics, messages, statistics, data_end: dataEnd, footer, done: reader.done() }),
);
console.log(JSON.stringify(Object.fromEntries([...decoded.entries()].sort())));
