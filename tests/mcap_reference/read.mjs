// Reads an MCAP file with the reference implementation (@mcap/core's McapStreamReader) and prints one
// line of JSON: header, topics (sorted by name) with their schema, encodings and message counts, the
// number of messages, the summary's Statistics, and whether DataEnd, the Footer and the trailing magic
// were seen. Exit 1 (and a message on stderr) when the reader refuses the file.
// Usage: node read.mjs FILE.mcap       (tests/hal/test_mcap_writer.cpp runs it)
import { readFileSync } from "node:fs";
import { McapStreamReader } from "@mcap/core";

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
