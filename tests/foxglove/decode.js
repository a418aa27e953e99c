// Decode every message of an MCAP file with Foxglove's own libraries: @mcap/core reads the
// records, @foxglove/rosmsg parses each ros2msg schema, @foxglove/rosmsg2-serialization
// decodes the CDR. Prints a JSON summary: counts per topic, frame ids of visual topics.
const fs = require('fs');
const { McapStreamReader } = require('@mcap/core');
const { parse } = require('@foxglove/rosmsg');
const { MessageReader } = require('@foxglove/rosmsg2-serialization');
const fzstd = require('fzstd');

const data = fs.readFileSync(process.argv[2]);
const reader = new McapStreamReader({
  decompressHandlers: { zstd: (buf, size) => fzstd.decompress(buf, new Uint8Array(Number(size))) },
});
reader.append(data);
const schemas = new Map(), channels = new Map(), readers = new Map();
const counts = {}, frames = {};
let rec, header = null, metadata = [], footer = false;
while ((rec = reader.nextRecord())) {
  if (rec.type === 'Header') header = rec;
  else if (rec.type === 'Schema') schemas.set(rec.id, rec);
  else if (rec.type === 'Channel') {
    channels.set(rec.id, rec);
    const s = schemas.get(rec.schemaId);
    if (s.encoding !== 'ros2msg') throw new Error('schema encoding ' + s.encoding);
    const defs = parse(new TextDecoder().decode(s.data), { ros2: true });
    readers.set(rec.id, new MessageReader(defs));
  } else if (rec.type === 'Message') {
    const ch = channels.get(rec.channelId);
    const msg = readers.get(rec.channelId).readMessage(rec.data);
    counts[ch.topic] = (counts[ch.topic] || 0) + 1;
    const hdrs = msg.markers ? msg.markers.map((m) => m.header) : (msg.header ? [msg.header] : []);
    for (const h of hdrs) { (frames[ch.topic] = frames[ch.topic] || new Set()).add(h.frame_id); }
  } else if (rec.type === 'Metadata') metadata.push(rec.name);
  else if (rec.type === 'Footer') footer = true;
}
const fr = {};
for (const [k, v] of Object.entries(frames)) fr[k] = [...v];
console.log(JSON.stringify({ profile: header.profile, counts, frames: fr, metadata, footer,
                             done: reader.done() }));
