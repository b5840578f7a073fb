// scanplan view: the browser side.
//
// Reads window.SCANPLAN_VIEW (set by data.js, contract version 1, see
// README.md) and draws it with three.js: meshes, per-iteration deficient
// triangles, clusters, view frustums and flights, plus home and the ROI.
// Frame: local ENU metres, z up (camera.up = +z).
//
// Test hook: after the scene is built and the first frame rendered, sets
// window.scanplanViewer = {counts, ready: true}, writes JSON.stringify(counts)
// into <pre id="scanplan-counts"> and appends " [ready]" to document.title.
// On any error during start-up: <pre id="scanplan-error"> holds the message
// and the title ends with " [error]".

import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { Line2 } from 'three/examples/jsm/lines/Line2.js';
import { LineGeometry } from 'three/examples/jsm/lines/LineGeometry.js';
import { LineMaterial } from 'three/examples/jsm/lines/LineMaterial.js';
import { LineSegments2 } from 'three/examples/jsm/lines/LineSegments2.js';
import { LineSegmentsGeometry } from 'three/examples/jsm/lines/LineSegmentsGeometry.js';
import { decodeTyped } from './decode.js';

const DEFICIENT_COLOR = 0xff7a00;
const ROI_COLOR = 0xe6b800;
const HOME_COLOR = 0xd62728;
const GREY = 0xb4b4b4;
const BACKGROUND = 0xe8edf2;
const KINDS = ['deficient', 'clusters', 'views', 'flights'];

// ---------------------------------------------------------------- helpers

function $(id) { return document.getElementById(id); }

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v;
    else if (k === 'text') e.textContent = v;
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
}

function isVec3(p) {
  return Array.isArray(p) && p.length >= 3 && p.slice(0, 3).every(Number.isFinite);
}

function vec3(p, what) {
  if (!isVec3(p)) throw new Error(`${what}: expected [x, y, z] numbers, got ${JSON.stringify(p)}`);
  return new THREE.Vector3(p[0], p[1], p[2]);
}

function list(a) { return Array.isArray(a) ? a : []; }

// A stable, well-spread colour per cluster id (golden-ratio hues).
const clusterColorCache = new Map();
function clusterColor(id) {
  const key = Number.isFinite(id) ? id : -1;
  if (!clusterColorCache.has(key)) {
    const c = new THREE.Color();
    if (key < 0) c.set(0x555555);
    else c.setHSL(((key * 0.618033988749895) + 0.11) % 1, 0.8, 0.42);
    clusterColorCache.set(key, c);
  }
  return clusterColorCache.get(key);
}

// sRGB byte -> linear float, since three.js treats vertex colours as linear.
const SRGB_TO_LINEAR = (() => {
  const t = new Float32Array(256);
  for (let i = 0; i < 256; ++i) {
    const c = i / 255;
    t[i] = c <= 0.04045 ? c / 12.92 : Math.pow((c + 0.055) / 1.055, 2.4);
  }
  return t;
})();

function fmt(x, digits) {
  return Number.isFinite(x) ? x.toFixed(digits) : '–';
}

function fmtVec(p, digits) {
  return isVec3(p) ? `(${p.slice(0, 3).map((v) => v.toFixed(digits)).join(', ')})` : '–';
}

function textSprite(text, heightWorld) {
  const canvas = document.createElement('canvas');
  const ctx = canvas.getContext('2d');
  const font = 'bold 40px sans-serif';
  ctx.font = font;
  const w = Math.ceil(ctx.measureText(text).width) + 24;
  canvas.width = w;
  canvas.height = 56;
  ctx.font = font;
  ctx.fillStyle = 'rgba(255,255,255,0.85)';
  ctx.fillRect(0, 0, w, 56);
  ctx.fillStyle = '#222';
  ctx.textBaseline = 'middle';
  ctx.fillText(text, 12, 30);
  const tex = new THREE.CanvasTexture(canvas);
  tex.colorSpace = THREE.SRGBColorSpace;
  const mat = new THREE.SpriteMaterial({ map: tex, depthTest: false });
  const s = new THREE.Sprite(mat);
  s.scale.set(heightWorld * w / 56, heightWorld, 1);
  s.renderOrder = 10;
  return s;
}

// ----------------------------------------------------------- scene builders

// One BufferGeometry from a data.js mesh record; throws naming the mesh.
function meshGeometry(m) {
  const what = `mesh "${m.id}"`;
  const pos = decodeTyped(m.positions, Float32Array, 3, `${what} positions`);
  const geom = new THREE.BufferGeometry();
  if (!pos || pos.length === 0) return geom;
  const nv = pos.length / 3;
  if (Number.isFinite(m.num_vertices) && m.num_vertices !== nv) {
    throw new Error(`${what}: positions hold ${nv} vertices but num_vertices is ${m.num_vertices}`);
  }
  geom.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  const idx = decodeTyped(m.indices, Uint32Array, 3, `${what} indices`);
  if (idx) {
    for (let i = 0; i < idx.length; ++i) {
      if (idx[i] >= nv) {
        throw new Error(`${what}: index ${idx[i]} at element ${i} is out of range ` +
                        `(${nv} vertices)`);
      }
    }
    geom.setIndex(new THREE.BufferAttribute(idx, 1));
  } else if (nv % 3 !== 0) {
    throw new Error(`${what}: no indices and ${nv} vertices is not a triangle soup`);
  }
  const ntri = (idx ? idx.length : nv) / 3;
  if (Number.isFinite(m.num_triangles) && m.num_triangles !== ntri) {
    throw new Error(`${what}: indices hold ${ntri} triangles but num_triangles is ${m.num_triangles}`);
  }
  const col = decodeTyped(m.colors, Uint8Array, 3, `${what} colors`);
  if (col) {
    if (col.length !== pos.length) {
      throw new Error(`${what}: colors hold ${col.length / 3} entries for ${nv} vertices`);
    }
    const lin = new Float32Array(col.length);
    for (let i = 0; i < col.length; ++i) lin[i] = SRGB_TO_LINEAR[col[i]];
    geom.setAttribute('color', new THREE.BufferAttribute(lin, 3));
  }
  geom.computeVertexNormals();
  geom.computeBoundingBox();
  geom.computeBoundingSphere();
  return geom;
}

function triangleCount(geom) {
  if (geom.index) return geom.index.count / 3;
  const p = geom.getAttribute('position');
  return p ? p.count / 3 : 0;
}

// Frustum corner basis for a view: forward f toward look_at (or from
// yaw/pitch when look_at is missing or equal to the position), right r
// horizontal, up u = r x f. Yaw is clockwise from north (+y), pitch 0 =
// horizon, -90 = nadir.
function viewBasis(v, pos) {
  const deg = Math.PI / 180;
  const yaw = Number.isFinite(v.yaw_deg) ? v.yaw_deg * deg : null;
  const pitch = Number.isFinite(v.pitch_deg) ? v.pitch_deg * deg : 0;
  let f = null;
  if (isVec3(v.look_at)) {
    f = new THREE.Vector3(...v.look_at.slice(0, 3)).sub(pos);
    if (f.lengthSq() < 1e-12) f = null;
  }
  if (!f) {
    const y = yaw ?? 0;
    f = new THREE.Vector3(Math.sin(y) * Math.cos(pitch), Math.cos(y) * Math.cos(pitch),
                          Math.sin(pitch));
  }
  f.normalize();
  const r = new THREE.Vector3().crossVectors(f, new THREE.Vector3(0, 0, 1));
  if (r.lengthSq() < 1e-8) {  // looking straight up or down: use the heading
    const y = yaw ?? 0;
    r.set(Math.cos(y), -Math.sin(y), 0);
    if (f.z > 0) r.negate();
  }
  r.normalize();
  const u = new THREE.Vector3().crossVectors(r, f).normalize();
  return { f, r, u };
}

// ---------------------------------------------------------------- the app

function start() {
  const data = window.SCANPLAN_VIEW;
  if (data === undefined || data === null || typeof data !== 'object') {
    throw new Error('window.SCANPLAN_VIEW is not set; hint: data.js must be next to ' +
                    'index.html and load before viewer.js');
  }
  if (data.format !== 'scanplan-view') {
    throw new Error(`data.js: format is ${JSON.stringify(data.format)}, expected "scanplan-view"`);
  }
  if (data.version !== 1) {
    throw new Error(`data.js: version ${JSON.stringify(data.version)} is not supported ` +
                    '(this viewer reads version 1); hint: rebuild the page with the same scanplan');
  }
  const title = typeof data.title === 'string' && data.title ? data.title : 'scanplan view';
  document.title = title;

  // --- renderer, scene, camera
  const container = $('viewport');
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
  renderer.setSize(container.clientWidth || window.innerWidth,
                   container.clientHeight || window.innerHeight);
  container.appendChild(renderer.domElement);

  const scene = new THREE.Scene();
  scene.background = new THREE.Color(BACKGROUND);
  const content = new THREE.Group();
  scene.add(content);

  // Fat lines (pixel widths) for frustums, flights and the ROI; their
  // materials need the canvas size, kept up to date on resize.
  const lineMaterials = [];
  function fatLine(params) {
    const m = new LineMaterial({ linewidth: 2, ...params });
    renderer.getSize(m.resolution);
    lineMaterials.push(m);
    return m;
  }
  const flat = (pts) => pts.flatMap((p) => [p.x, p.y, p.z]);

  const layers = [];  // {key, label, object, section}
  const counts = {};
  const pickables = [];

  // --- meshes
  const meshGroups = [];
  const seenIds = new Set();
  const meshes = list(data.meshes);
  meshes.forEach((m, i) => {
    if (!m || typeof m !== 'object') throw new Error(`meshes[${i}]: not an object`);
    const id = m.id !== undefined && m.id !== null ? String(m.id) : `mesh${i}`;
    if (seenIds.has(id)) throw new Error(`meshes[${i}]: duplicate mesh id "${id}"`);
    seenIds.add(id);
    const geom = meshGeometry({ ...m, id });
    const hasColor = !!geom.getAttribute('color');
    const mat = new THREE.MeshStandardMaterial({
      color: hasColor ? 0xffffff : GREY, vertexColors: hasColor, side: THREE.DoubleSide,
      roughness: 0.9, metalness: 0.0,
    });
    const mesh = new THREE.Mesh(geom, mat);
    mesh.userData.role = 'mesh';
    content.add(mesh);
    const ntri = triangleCount(geom);
    counts[`mesh:${id}`] = ntri;
    let label = m.name || id;
    label += ` (${ntri.toLocaleString('en-US')} tri`;
    if (Number.isFinite(m.decimated_from) && m.decimated_from !== ntri) {
      label += ` of ${m.decimated_from.toLocaleString('en-US')}`;
    }
    label += ')';
    meshGroups.push({ m, mesh });
    layers.push({ key: `mesh:${id}`, label, object: mesh, section: 'Meshes' });
  });
  // Default: the truth when there is one, else the newest preview (they
  // overlap, so showing several at once only z-fights).
  if (meshGroups.length) {
    let shown = meshGroups.find((g) => g.m.kind === 'truth');
    if (!shown) {
      shown = meshGroups.reduce((best, g) =>
        ((g.m.iteration ?? -1) >= (best.m.iteration ?? -1) ? g : best));
    }
    for (const g of meshGroups) g.mesh.visible = g === shown;
  }

  // --- bounds of the data (to size markers and fit the camera)
  const bounds = new THREE.Box3();
  for (const g of meshGroups) {
    if (g.mesh.geometry.boundingBox) bounds.union(g.mesh.geometry.boundingBox);
  }
  const iterations = list(data.iterations);
  for (const it of iterations) {
    if (!it) continue;
    for (const v of list(it.views)) {
      if (v && isVec3(v.position)) bounds.expandByPoint(new THREE.Vector3(...v.position));
    }
    for (const fl of list(it.flights)) {
      for (const p of list(fl && fl.points)) if (isVec3(p)) bounds.expandByPoint(new THREE.Vector3(...p));
    }
    for (const c of list(it.clusters)) {
      if (c && isVec3(c.centroid)) bounds.expandByPoint(new THREE.Vector3(...c.centroid));
    }
  }
  const roiZ = Number.isFinite(data.roi_z) ? data.roi_z : 0;
  for (const p of list(data.roi)) {
    if (Array.isArray(p) && Number.isFinite(p[0]) && Number.isFinite(p[1])) {
      bounds.expandByPoint(new THREE.Vector3(p[0], p[1], roiZ));
    }
  }
  if (isVec3(data.home)) bounds.expandByPoint(new THREE.Vector3(...data.home));
  if (bounds.isEmpty()) bounds.set(new THREE.Vector3(-10, -10, 0), new THREE.Vector3(10, 10, 5));
  const sphere = bounds.getBoundingSphere(new THREE.Sphere());
  const radius = Math.max(sphere.radius, 1);
  // Frustum depth: ~1.5 m, growing for big scenes so cameras stay visible.
  const unit = Math.max(1.5, radius / 25);

  // --- camera shape
  const cam = data.camera;
  let halfW = 0.5, halfH = 0.375;  // 4:3, ~53 degrees horizontal when unknown
  if (cam && cam.width > 0 && cam.height > 0 && cam.fx > 0) {
    halfW = cam.width / 2 / cam.fx;
    halfH = cam.height / 2 / (cam.fy > 0 ? cam.fy : cam.fx);
  }

  // Shared geometries.
  const clusterSphere = new THREE.SphereGeometry(unit * 0.3, 16, 12);
  const pickSphere = new THREE.SphereGeometry(unit * 0.45, 8, 6);
  const pickMaterial = new THREE.MeshBasicMaterial({ visible: false });
  const arrowCone = new THREE.ConeGeometry(unit * 0.2, unit * 0.6, 12);
  const Y = new THREE.Vector3(0, 1, 0);

  // --- iterations
  const iterInfo = [];
  iterations.forEach((it, ii) => {
    if (!it || typeof it !== 'object') throw new Error(`iterations[${ii}]: not an object`);
    const n = Number.isFinite(it.index) ? it.index : ii;
    const name = it.name || (n === 0 ? 'Survey' : `Iteration ${n}`);
    const section = `${name}`;
    const groups = {};
    for (const k of KINDS) {
      groups[k] = new THREE.Group();
      groups[k].name = `iter${n}:${k}`;
      content.add(groups[k]);
    }

    // deficient triangles: one orange soup mesh drawn over the preview
    let ndef = 0;
    if (it.deficient && it.deficient.positions) {
      const what = `iterations[${ii}].deficient positions`;
      const soup = decodeTyped(it.deficient.positions, Float32Array, 9, what);
      if (soup && soup.length) {
        const ntri = soup.length / 9;
        if (Number.isFinite(it.deficient.num_triangles) && it.deficient.num_triangles !== ntri) {
          throw new Error(`${what}: ${ntri} triangles but num_triangles is ${it.deficient.num_triangles}`);
        }
        const g = new THREE.BufferGeometry();
        g.setAttribute('position', new THREE.BufferAttribute(soup, 3));
        g.computeVertexNormals();
        const mat = new THREE.MeshStandardMaterial({
          color: DEFICIENT_COLOR, emissive: DEFICIENT_COLOR, emissiveIntensity: 0.35,
          side: THREE.DoubleSide, roughness: 0.8, polygonOffset: true,
          polygonOffsetFactor: -2, polygonOffsetUnits: -4,
        });
        const mesh = new THREE.Mesh(g, mat);
        mesh.userData.role = 'deficient';
        groups.deficient.add(mesh);
      }
    }
    for (const c of groups.deficient.children) {
      if (c.userData.role === 'deficient') ndef += triangleCount(c.geometry);
    }

    // clusters: sphere at the centroid + a short line along the normal
    const normalPts = [];
    const normalCols = [];
    list(it.clusters).forEach((c, ci) => {
      if (!c) return;
      const p = vec3(c.centroid, `iterations[${ii}].clusters[${ci}].centroid`);
      const col = clusterColor(c.id);
      const s = new THREE.Mesh(clusterSphere, new THREE.MeshStandardMaterial({
        color: col, roughness: 0.5, emissive: col, emissiveIntensity: 0.25 }));
      s.position.copy(p);
      s.userData.role = 'cluster';
      s.userData.cluster = c;
      groups.clusters.add(s);
      if (isVec3(c.normal)) {
        const nrm = new THREE.Vector3(...c.normal.slice(0, 3));
        if (nrm.lengthSq() > 0) {
          nrm.normalize().multiplyScalar(unit * 1.2).add(p);
          normalPts.push(p.x, p.y, p.z, nrm.x, nrm.y, nrm.z);
          normalCols.push(col.r, col.g, col.b, col.r, col.g, col.b);
        }
      }
    });
    if (normalPts.length) {
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.Float32BufferAttribute(normalPts, 3));
      g.setAttribute('color', new THREE.Float32BufferAttribute(normalCols, 3));
      groups.clusters.add(new THREE.LineSegments(g, new THREE.LineBasicMaterial({ vertexColors: true })));
    }

    // views: a frustum per view + a sight line to look_at + a pick sphere
    const sightPts = [];
    const sightCols = [];
    list(it.views).forEach((v, vi) => {
      if (!v) return;
      const pos = vec3(v.position, `iterations[${ii}].views[${vi}].position`);
      const { f, r, u } = viewBasis(v, pos);
      const c = f.clone().multiplyScalar(unit).add(pos);
      const rw = r.clone().multiplyScalar(unit * halfW);
      const uh = u.clone().multiplyScalar(unit * halfH);
      const tl = c.clone().sub(rw).add(uh), tr = c.clone().add(rw).add(uh);
      const br = c.clone().add(rw).sub(uh), bl = c.clone().sub(rw).sub(uh);
      const tip = c.clone().add(u.clone().multiplyScalar(unit * halfH * 1.6));
      const tml = c.clone().sub(rw.clone().multiplyScalar(0.4)).add(uh);
      const tmr = c.clone().add(rw.clone().multiplyScalar(0.4)).add(uh);
      const segs = [pos, tl, pos, tr, pos, br, pos, bl, tl, tr, tr, br, br, bl, bl, tl,
                    tml, tip, tip, tmr];  // the small triangle marks image up
      const g = new LineSegmentsGeometry().setPositions(flat(segs));
      const col = clusterColor(v.cluster);
      const flown = v.flown !== false;
      const mat = flown
        ? fatLine({ color: col, linewidth: 2 })
        : fatLine({ color: col, linewidth: 1.5, dashed: true, dashSize: unit * 0.12,
                    gapSize: unit * 0.09, transparent: true, opacity: 0.6 });
      const fr = new LineSegments2(g, mat);
      if (!flown) fr.computeLineDistances();
      fr.userData.role = 'frustum';
      fr.userData.view = v;
      fr.userData.iteration = name;
      groups.views.add(fr);
      if (isVec3(v.look_at)) {
        sightPts.push(pos.x, pos.y, pos.z, v.look_at[0], v.look_at[1], v.look_at[2]);
        sightCols.push(col.r, col.g, col.b, col.r, col.g, col.b);
      }
      const ps = new THREE.Mesh(pickSphere, pickMaterial);
      ps.position.copy(pos);
      ps.userData.role = 'pick';
      ps.userData.frustum = fr;
      groups.views.add(ps);
      pickables.push(ps, fr);
    });
    if (sightPts.length) {
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.Float32BufferAttribute(sightPts, 3));
      g.setAttribute('color', new THREE.Float32BufferAttribute(sightCols, 3));
      groups.views.add(new THREE.LineSegments(g, new THREE.LineBasicMaterial({
        vertexColors: true, transparent: true, opacity: 0.3 })));
    }

    // flights: a polyline per flight + cones pointing along the segments
    list(it.flights).forEach((fl, fi) => {
      if (!fl) return;
      const pts = list(fl.points).map((p, pi) =>
        vec3(p, `iterations[${ii}].flights[${fi}].points[${pi}]`));
      if (pts.length < 2) return;
      let col;
      try { col = new THREE.Color(fl.color || '#1f77b4'); } catch { col = new THREE.Color(0x1f77b4); }
      const line = new Line2(new LineGeometry().setPositions(flat(pts)),
                             fatLine({ color: col, linewidth: 3 }));
      line.computeLineDistances();
      line.userData.role = 'flight';
      line.userData.flight = fl;
      groups.flights.add(line);
      // Arrows: one at each segment's middle, more on long segments.
      const spacing = unit * 8;
      const placements = [];
      for (let k = 0; k + 1 < pts.length; ++k) {
        const a = pts[k], b = pts[k + 1];
        const len = a.distanceTo(b);
        if (len < unit * 0.8) continue;
        const dir = b.clone().sub(a).divideScalar(len);
        const m = Math.max(1, Math.floor(len / spacing));
        for (let j = 0; j < m; ++j) placements.push([a.clone().lerp(b, (j + 0.5) / m), dir]);
      }
      if (placements.length) {
        const inst = new THREE.InstancedMesh(arrowCone, new THREE.MeshStandardMaterial({
          color: col, emissive: col, emissiveIntensity: 0.3 }), placements.length);
        const mtx = new THREE.Matrix4();
        const q = new THREE.Quaternion();
        const one = new THREE.Vector3(1, 1, 1);
        placements.forEach(([p, d], k) => {
          q.setFromUnitVectors(Y, d);
          inst.setMatrixAt(k, mtx.compose(p, q, one));
        });
        inst.userData.role = 'arrows';
        inst.computeBoundingSphere();
        groups.flights.add(inst);
      }
    });

    const byRole = (grp, role) => grp.children.filter((c) => c.userData.role === role);
    const flightLines = byRole(groups.flights, 'flight');
    counts[`iter${n}:deficient`] = ndef;
    counts[`iter${n}:clusters`] = byRole(groups.clusters, 'cluster').length;
    counts[`iter${n}:views`] = byRole(groups.views, 'frustum').length;
    counts[`iter${n}:flights`] = flightLines.length;
    counts[`iter${n}:flight_points`] =
      flightLines.reduce((s, l) => s + l.geometry.getAttribute('instanceStart').count + 1, 0);
    const labels = {
      deficient: `deficient (${ndef.toLocaleString('en-US')} tri)`,
      clusters: `clusters (${counts[`iter${n}:clusters`]})`,
      views: `views (${counts[`iter${n}:views`]})`,
      flights: `flights (${counts[`iter${n}:flights`]})`,
    };
    for (const k of KINDS) {
      layers.push({ key: `iter${n}:${k}`, label: labels[k], object: groups[k], section });
    }
    iterInfo.push({ n, name });
  });
  // Default layers: every flight, the newest iteration's views; the
  // deficient triangles and clusters (and older views) one click away, so
  // the first look is not a wall of frustums.
  const lastWithViews = layers.filter((L) => L.key.endsWith(':views') && L.object.children.length)
    .map((L) => L.key).pop();
  for (const L of layers) {
    if (/^iter\d+:(deficient|clusters)$/.test(L.key)) L.object.visible = false;
    if (/^iter\d+:views$/.test(L.key) && L.key !== lastWithViews) L.object.visible = false;
  }

  // --- home
  const homeGroup = new THREE.Group();
  content.add(homeGroup);
  if (isVec3(data.home)) {
    const h = new THREE.Vector3(...data.home);
    const cone = new THREE.Mesh(new THREE.ConeGeometry(unit * 0.35, unit * 0.9, 16),
      new THREE.MeshStandardMaterial({ color: HOME_COLOR, emissive: HOME_COLOR, emissiveIntensity: 0.3 }));
    cone.rotation.x = -Math.PI / 2;  // tip down, onto the home point
    cone.position.copy(h).add(new THREE.Vector3(0, 0, unit * 0.45));
    cone.userData.role = 'home';
    homeGroup.add(cone);
    const label = textSprite('home', unit * 0.8);
    label.position.copy(h).add(new THREE.Vector3(0, 0, unit * 1.6));
    homeGroup.add(label);
  }
  counts.home = homeGroup.children.some((c) => c.userData.role === 'home') ? 1 : 0;
  layers.push({ key: 'home', label: 'home', object: homeGroup, section: 'Scene' });

  // --- ROI
  const roiGroup = new THREE.Group();
  content.add(roiGroup);
  const roiPts = list(data.roi)
    .filter((p) => Array.isArray(p) && Number.isFinite(p[0]) && Number.isFinite(p[1]))
    .map((p) => new THREE.Vector3(p[0], p[1], roiZ + 0.02));
  if (roiPts.length >= 3) {
    const loop = new Line2(new LineGeometry().setPositions(flat([...roiPts, roiPts[0]])),
                           fatLine({ color: ROI_COLOR, linewidth: 2.5 }));
    loop.userData.role = 'roi';
    roiGroup.add(loop);
  }
  counts.roi = roiGroup.children.some((c) => c.userData.role === 'roi') ? 1 : 0;
  layers.push({ key: 'roi', label: 'ROI', object: roiGroup, section: 'Scene' });

  // --- grid (not a counted layer)
  const gridSize = Math.pow(10, Math.ceil(Math.log10(radius * 2.5)));
  const step = gridSize / 20;
  const gridExtent = Math.ceil(radius * 2.4 / step) * step;
  const grid = new THREE.GridHelper(gridExtent, Math.round(gridExtent / step), 0x9aa5b1, 0xc8d0d8);
  grid.rotation.x = Math.PI / 2;
  grid.position.set(Math.round(sphere.center.x / step) * step, Math.round(sphere.center.y / step) * step,
                    Math.min(bounds.min.z, roiZ) - 0.05);
  scene.add(grid);

  // --- lights
  const hemi = new THREE.HemisphereLight(0xffffff, 0x8a8070, 1.6);
  hemi.position.set(0, 0, 1);
  scene.add(hemi);
  const sun = new THREE.DirectionalLight(0xffffff, 1.8);
  sun.position.copy(sphere.center).add(new THREE.Vector3(0.5, -0.8, 1.2).multiplyScalar(radius));
  sun.target.position.copy(sphere.center);
  scene.add(sun, sun.target);

  // --- camera and controls
  const aspect = renderer.domElement.width / Math.max(renderer.domElement.height, 1);
  const camera = new THREE.PerspectiveCamera(45, aspect, radius / 1000, radius * 100);
  camera.up.set(0, 0, 1);
  const controls = new OrbitControls(camera, renderer.domElement);
  // The layer panel covers the left of the canvas: shift the image centre
  // right by half its width (when the window is wide enough).
  let usableWidth = 1;
  function setViewOffset() {
    const w = renderer.domElement.clientWidth || window.innerWidth;
    const h = renderer.domElement.clientHeight || window.innerHeight;
    const panel = $('panel');
    const pw = panel && w >= 800 ? panel.offsetWidth + 8 : 0;
    camera.aspect = w / Math.max(h, 1);
    if (pw > 0) camera.setViewOffset(w, h, -pw / 2, 0, w, h);
    else camera.clearViewOffset();
    camera.updateProjectionMatrix();
    usableWidth = Math.max(w - pw, 1) / w;
  }
  // Look from the side the cameras look from (the mean horizontal direction
  // from look_at to position over all views; nadir views add nothing), else
  // from the south-east; 35 degrees above the horizon.
  const viewSide = new THREE.Vector2();
  let nSide = 0;
  for (const it of iterations) {
    for (const v of list(it && it.views)) {
      if (!v || !isVec3(v.position) || !isVec3(v.look_at)) continue;
      const d = new THREE.Vector2(v.position[0] - v.look_at[0], v.position[1] - v.look_at[1]);
      if (d.length() > 1e-6) { viewSide.add(d.normalize()); ++nSide; }
    }
  }
  const az = nSide && viewSide.length() > 0.2 * nSide
    ? Math.atan2(viewSide.y, viewSide.x) : Math.atan2(-1.0, 0.55);
  const elev = 35 * Math.PI / 180;
  const viewDir = new THREE.Vector3(Math.cos(az) * Math.cos(elev), Math.sin(az) * Math.cos(elev),
                                    Math.sin(elev));
  function fitCamera() {
    setViewOffset();
    const vfov = camera.fov * Math.PI / 180;
    const hfov = 2 * Math.atan(Math.tan(vfov / 2) * camera.aspect * usableWidth);
    const dist = radius / Math.sin(Math.min(vfov, hfov) / 2) * 0.9;
    const dir = viewDir;
    camera.position.copy(sphere.center).addScaledVector(dir, dist);
    controls.target.copy(sphere.center);
    camera.lookAt(sphere.center);
    controls.update();
  }
  fitCamera();

  let pending = false;
  function render() { renderer.render(scene, camera); }
  function requestRender() {
    if (pending) return;
    pending = true;
    requestAnimationFrame(() => { pending = false; render(); });
  }
  controls.addEventListener('change', requestRender);
  window.addEventListener('resize', () => {
    const w = container.clientWidth || window.innerWidth;
    const h = container.clientHeight || window.innerHeight;
    renderer.setSize(w, h);
    for (const m of lineMaterials) renderer.getSize(m.resolution);
    setViewOffset();
    requestRender();
  });

  // --- UI: layer panel
  buildPanel({ data, title, layers, grid, requestRender, fitCamera, iterInfo });

  // --- picking
  const raycaster = new THREE.Raycaster();
  let selected = null;
  let selectedMat = null;
  const highlight = fatLine({ color: 0x000000, linewidth: 4 });
  function visibleChain(o) {
    for (let p = o.parent; p; p = p.parent) if (!p.visible) return false;
    return true;
  }
  function select(fr) {
    if (selected) selected.material = selectedMat;
    selected = fr;
    if (fr) {
      selectedMat = fr.material;
      fr.material = highlight;
      showView(fr.userData.view, fr.userData.iteration);
    } else {
      hideView();
    }
    requestRender();
  }
  let down = null;
  renderer.domElement.addEventListener('pointerdown', (e) => { down = [e.clientX, e.clientY]; });
  renderer.domElement.addEventListener('pointerup', (e) => {
    if (!down || Math.hypot(e.clientX - down[0], e.clientY - down[1]) > 4) return;
    const rect = renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((e.clientX - rect.left) / rect.width) * 2 - 1,
                                  -((e.clientY - rect.top) / rect.height) * 2 + 1);
    raycaster.setFromCamera(ndc, camera);
    const hit = raycaster.intersectObjects(pickables, false).find((h) => visibleChain(h.object));
    const o = hit ? hit.object : null;
    select(o ? (o.userData.role === 'frustum' ? o : o.userData.frustum) : null);
  });
  $('info-close').addEventListener('click', () => select(null));
  window.addEventListener('keydown', (e) => { if (e.key === 'Escape') select(null); });

  // --- first frame, then the test hook
  render();
  window.scanplanViewer = { counts, ready: true, scene, camera, renderer, controls };
  const pre = $('scanplan-counts');
  pre.textContent = JSON.stringify(counts);
  // For capture.mjs: where the layer panel ends (CSS px; the canvas alone is
  // right of it) and which WebGL implementation drew the frame.
  const panelRect = $('panel').getBoundingClientRect();
  pre.setAttribute('data-panel-right', String(Math.ceil(panelRect.right)));
  pre.setAttribute('data-panel-bottom', String(Math.ceil(panelRect.bottom)));
  const gl = renderer.getContext();
  const dbg = gl.getExtension('WEBGL_debug_renderer_info');
  pre.setAttribute('data-gl', String(gl.getParameter(dbg ? dbg.UNMASKED_RENDERER_WEBGL : gl.RENDERER)));
  document.title = `${title} [ready]`;
}

function buildPanel({ data, title, layers, grid, requestRender, fitCamera, iterInfo }) {
  $('title').textContent = title;
  const stats = [];
  if (typeof data.frame === 'string') stats.push(data.frame);
  stats.push(`${iterInfo.length} iteration${iterInfo.length === 1 ? '' : 's'}`);
  $('subtitle').textContent = stats.join(' · ');

  const box = $('layers');
  const sections = new Map();
  for (const L of layers) {
    if (!sections.has(L.section)) sections.set(L.section, []);
    sections.get(L.section).push(L);
  }
  const sectionOrder = ['Meshes', ...[...sections.keys()].filter((s) => s !== 'Meshes' && s !== 'Scene'), 'Scene'];
  for (const s of sectionOrder) {
    const ls = sections.get(s) || [];
    if (s === 'Scene') ls.push({ key: 'grid', label: 'grid', object: grid });
    if (!ls.length) continue;
    const fs = el('fieldset');
    const legend = el('legend');
    const all = el('input', { type: 'checkbox', title: 'all layers of this group' });
    legend.append(el('label', {}, all, ` ${s}`));
    fs.append(legend);
    const boxes = [];
    for (const L of ls) {
      const cb = el('input', { type: 'checkbox', 'data-layer': L.key });
      cb.checked = L.object.visible;
      cb.addEventListener('change', () => {
        L.object.visible = cb.checked;
        syncAll();
        requestRender();
      });
      boxes.push([cb, L]);
      fs.append(el('label', { class: 'layer' }, cb, ` ${L.label}`));
    }
    function syncAll() {
      const on = boxes.filter(([cb]) => cb.checked).length;
      all.checked = on === boxes.length;
      all.indeterminate = on > 0 && on < boxes.length;
    }
    all.addEventListener('change', () => {
      for (const [cb, L] of boxes) { cb.checked = all.checked; L.object.visible = all.checked; }
      syncAll();
      requestRender();
    });
    syncAll();
    box.append(fs);
  }

  const leg = $('legend');
  const item = (swatch, text) => el('div', { class: 'legend-item' }, swatch, el('span', { text }));
  const sw = (color, cls = 'swatch') => {
    const s = el('span', { class: cls });
    s.style.background = color;
    s.style.borderColor = color;
    return s;
  };
  const legendItems = list(data.coverage_legend).filter((x) => x && x.label);
  if (legendItems.length) {
    leg.append(el('div', { class: 'legend-title', text: 'Coverage' }));
    for (const x of legendItems) leg.append(item(sw(x.color || '#888'), x.label));
  }
  leg.append(el('div', { class: 'legend-title', text: 'Symbols' }));
  leg.append(item(sw('#ff7a00'), 'insufficient detail (deficient)'));
  const fr = el('span', { class: 'swatch frustum' });
  leg.append(item(fr, 'view frustum (colour = cluster; dashed = not flown)'));
  leg.append(item(sw('#1f77b4', 'swatch line'), 'flight path, cones point along it'));
  leg.append(item(sw('#e6b800', 'swatch line'), 'ROI'));
  leg.append(item(sw('#d62728', 'swatch dot'), 'home'));

  $('reset').addEventListener('click', () => { fitCamera(); requestRender(); });
}

function showView(v, iterName) {
  const info = $('info');
  const body = $('info-body');
  body.replaceChildren();
  const rows = [
    ['iteration', iterName],
    ['view id', v.id ?? '–'],
    ['cluster', v.cluster ?? '–'],
    ['position (m)', fmtVec(v.position, 3)],
    ['look at (m)', fmtVec(v.look_at, 3)],
    ['yaw (° cw from N)', fmt(v.yaw_deg, 1)],
    ['pitch (°)', fmt(v.pitch_deg, 1)],
    ['GSD', Number.isFinite(v.gsd_m_per_px) ? `${(v.gsd_m_per_px * 1000).toFixed(2)} mm/px` : '–'],
    ['distance (m)', fmt(v.distance_m, 2)],
    ['flown', v.flown === false ? 'no' : 'yes'],
  ];
  const table = el('table');
  for (const [k, val] of rows) table.append(el('tr', {}, el('th', { text: k }), el('td', { text: String(val) })));
  body.append(table);
  if (typeof v.photo === 'string' && v.photo) {
    const img = el('img', { src: v.photo, alt: v.photo });
    const cap = el('div', { class: 'photo-caption', text: v.photo });
    img.addEventListener('error', () => { cap.textContent = `photo not found: ${v.photo}`; img.remove(); });
    body.append(img, cap);
  } else {
    body.append(el('div', { class: 'photo-caption', text: 'no photo for this view' }));
  }
  info.hidden = false;
}

function hideView() { $('info').hidden = true; }

function fail(err) {
  const msg = (err && err.message) ? err.message : String(err);
  let pre = $('scanplan-error');
  if (!pre) {
    pre = el('pre', { id: 'scanplan-error' });
    document.body.append(pre);
  }
  pre.textContent = msg;
  pre.hidden = false;
  window.scanplanViewer = { counts: {}, ready: false, error: msg };
  const base = document.title.replace(/ \[(ready|error)\]$/, '') || 'scanplan view';
  document.title = `${base} [error]`;
  console.error(err);
}

function boot() {
  try {
    start();
  } catch (e) {
    fail(e);
  }
}

if (document.readyState === 'loading') {
  document.addEventListener('DOMContentLoaded', boot);
} else {
  boot();
}
