// Reads scanplan's mission exports with third-party npm parsers and prints
// what they found as one JSON object per file, for tests/cli_export_test.cc:
//   node read_exports.mjs FILE...
// .kml      @xmldom/xmldom parses it, @tmcw/togeojson converts it: features
//           by geometry type, and the Camera elements
// .geojson  @placemarkio/check-geojson validates it: features by geometry type
// .kmz      jszip lists it, @xmldom/xmldom parses each member: Placemarks,
//           action groups, the first point's coordinates
// A parser's error is printed as {"file": F, "error": "..."} with exit code 1.

import { readFileSync } from "node:fs";
import { DOMParser } from "@xmldom/xmldom";
import { kml as kmlToGeoJson } from "@tmcw/togeojson";
import { check } from "@placemarkio/check-geojson";
import JSZip from "jszip";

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
  throw new Error(`${file}: not a .kml, .geojson or .kmz file`);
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
