// Reads scanplan's mission exports with third-party npm parsers and prints
// what they found as one JSON object per file, for tests/cli_export_test.cc:
//   node read_exports.mjs FILE...
// .kml      @xmldom/xmldom parses it, @tmcw/togeojson converts it: features
//           by geometry type, and the Camera elements
// .geojson  @placemarkio/check-geojson validates it: features by geometry type
// .kmz      jszip lists it, @xmldom/xmldom parses each member: Placemarks,
//           action groups, the first point's coordinates
// .plan     (QGroundControl JSON) and .waypoints (QGC WPL 110): each mission
//           item checked against MAVLink's own definitions (node-mavlink's
//           common and ardupilotmega dialects: the MAV_CMD and MAV_FRAME
//           must exist) and sent through a MISSION_ITEM_INT message, as a
//           ground station uploads it: serialized by node-mavlink's MAVLink 2
//           protocol and parsed back, every field compared; counts of
//           commands by MAVLink name and the first position
// A parser's error is printed as {"file": F, "error": "..."} with exit code 1.

import { readFileSync } from "node:fs";
import { DOMParser } from "@xmldom/xmldom";
import { kml as kmlToGeoJson } from "@tmcw/togeojson";
import { check } from "@placemarkio/check-geojson";
import JSZip from "jszip";
import { MavLinkProtocolV2, common, ardupilotmega } from "node-mavlink";

// A mission item as a ground station uploads it: MISSION_ITEM_INT through
// MAVLink 2, read back. Throws naming the item when MAVLink does not know the
// command or frame or the round trip changes a field.
function uploadItem(protocol, file, seq, item) {
  const name = common.MavCmd[item.command] || ardupilotmega.MavCmd[item.command];
  if (name === undefined) throw new Error(`${file}: item ${seq}: command ${item.command} is not a MAV_CMD`);
  if (common.MavFrame[item.frame] === undefined) {
    throw new Error(`${file}: item ${seq}: frame ${item.frame} is not a MAV_FRAME`);
  }
  const message = new common.MissionItemInt();
  Object.assign(message, {
    targetSystem: 1, targetComponent: 1, seq, frame: item.frame, command: item.command,
    current: item.current, autocontinue: item.autocontinue,
    param1: item.params[0], param2: item.params[1], param3: item.params[2], param4: item.params[3],
    // A command without a position (NaN latitude, longitude) is sent with 0.
    x: Number.isNaN(item.params[4]) ? 0 : Math.round(item.params[4] * 1e7),
    y: Number.isNaN(item.params[5]) ? 0 : Math.round(item.params[5] * 1e7), z: item.params[6],
    missionType: 0,
  });
  const packet = protocol.serialize(message, seq % 256);
  const back = protocol.data(protocol.payload(packet), common.MissionItemInt);
  for (const field of ["seq", "frame", "command", "x", "y", "current", "autocontinue"]) {
    if (back[field] !== message[field]) {
      throw new Error(`${file}: item ${seq}: ${field} ${message[field]} came back as ${back[field]}`);
    }
  }
  for (const field of ["param1", "param2", "param3", "param4", "z"]) {
    const a = message[field], b = back[field];
    if (!(Number.isNaN(a) && Number.isNaN(b)) && Math.abs(a - b) > 1e-3 * Math.max(1, Math.abs(a))) {
      throw new Error(`${file}: item ${seq}: ${field} ${a} came back as ${b}`);
    }
  }
  return name;
}

function readMission(file, items) {
  const protocol = new MavLinkProtocolV2();
  const commands = {}, frames = {};
  items.forEach((item, seq) => {
    const name = uploadItem(protocol, file, seq, item);
    commands[name] = (commands[name] || 0) + 1;
    const frame = common.MavFrame[item.frame];
    frames[frame] = (frames[frame] || 0) + 1;
  });
  const first = items.find((i) => Number.isFinite(i.params[4]) && (i.params[4] !== 0 || i.params[5] !== 0));
  return {
    file, parser: "node-mavlink (MISSION_ITEM_INT, MAVLink 2)", items: items.length, commands,
    frames, first_position: first ? first.params.slice(4, 7) : null,
  };
}

function countByGeometry(features) {
  const counts = {};
  for (const feature of features) {
    const type = feature.geometry ? feature.geometry.type : "none";
    counts[type] = (counts[type] || 0) + 1;
  }
  return counts;
}

// xmldom reports malformed XML through onError; make it throw.
function parseXml(text, name) {
  return new DOMParser({
    onError: (level, message) => {
      if (level !== "warning") throw new Error(`${name}: ${level}: ${message}`);
    },
  }).parseFromString(text, "text/xml");
}

async function read(file) {
  if (file.endsWith(".kml")) {
    const doc = parseXml(readFileSync(file, "utf8"), file);
    const collection = kmlToGeoJson(doc);
    return {
      file,
      parser: "@tmcw/togeojson + @xmldom/xmldom",
      features: collection.features.length,
      geometries: countByGeometry(collection.features),
      cameras: doc.getElementsByTagName("Camera").length,
      first_line_points: (collection.features.find((f) => f.geometry && f.geometry.type === "LineString") || {
        geometry: { coordinates: [] },
      }).geometry.coordinates.length,
    };
  }
  if (file.endsWith(".geojson")) {
    const collection = check(readFileSync(file, "utf8"));  // throws on invalid GeoJSON
    return {
      file,
      parser: "@placemarkio/check-geojson",
      features: collection.features.length,
      geometries: countByGeometry(collection.features),
    };
  }
  if (file.endsWith(".kmz")) {
    const zip = await JSZip.loadAsync(readFileSync(file));
    const members = {};
    for (const name of Object.keys(zip.files).sort()) {
      const doc = parseXml(await zip.file(name).async("string"), `${file}/${name}`);
      const point = doc.getElementsByTagName("coordinates")[0];
      members[name] = {
        placemarks: doc.getElementsByTagName("Placemark").length,
        action_groups: doc.getElementsByTagName("wpml:actionGroup").length,
        photos: Array.from(doc.getElementsByTagName("wpml:actionActuatorFunc")).filter(
          (e) => e.textContent === "takePhoto").length,
        first_coordinates: point ? point.textContent.trim() : null,
      };
    }
    return { file, parser: "jszip + @xmldom/xmldom", members };
  }
  if (file.endsWith(".plan")) {
    const plan = JSON.parse(readFileSync(file, "utf8"));
    if (plan.fileType !== "Plan") throw new Error(`${file}: fileType is ${plan.fileType}, not Plan`);
    const items = plan.mission.items.map((item, seq) => {
      if (item.type !== "SimpleItem") throw new Error(`${file}: item ${seq} is a ${item.type}`);
      return { command: item.command, frame: item.frame, current: seq === 0 ? 1 : 0,
               autocontinue: item.autoContinue ? 1 : 0,
               params: item.params.map((p) => (p === null ? NaN : p)) };
    });
    return readMission(file, items);
  }
  if (file.endsWith(".waypoints")) {
    const lines = readFileSync(file, "utf8").split("\n").filter((l) => l.trim() !== "");
    if (lines[0].trim() !== "QGC WPL 110") throw new Error(`${file}: no "QGC WPL 110" header`);
    const items = lines.slice(1).map((line, i) => {
      const f = line.split("\t");
      if (f.length !== 12) throw new Error(`${file}:${i + 2}: ${f.length} fields, not 12`);
      const n = f.map(Number);
      if (n[0] !== i) throw new Error(`${file}:${i + 2}: sequence ${n[0]}, expected ${i}`);
      return { current: n[1], frame: n[2], command: n[3], params: n.slice(4, 11), autocontinue: n[11] };
    });
    return readMission(file, items);
  }
  throw new Error(`${file}: not a .kml, .geojson, .kmz, .plan or .waypoints file`);
}

let failed = false;
for (const file of process.argv.slice(2)) {
  try {
    console.log(JSON.stringify(await read(file)));
  } catch (error) {
    console.log(JSON.stringify({ file, error: String(error && error.message ? error.message : error) }));
    failed = true;
  }
}
process.exit(failed ? 1 : 0);
