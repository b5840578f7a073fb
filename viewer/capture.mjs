// node viewer/capture.mjs PAGE_DIR OUT_DIR [--chromium PATH]
//
// Test driver for the `scanplan view` page (node built-ins only):
//  1. serves PAGE_DIR on 127.0.0.1:<free port> (node:http);
//  2. runs headless chromium (fresh profile each run) with --dump-dom over
//     http, then with --screenshot=OUT_DIR/screenshot.png, then --dump-dom
//     over file://PAGE_DIR/index.html;
//  3. prints ONE JSON line:
//       {"counts": {...} | null, "error": null | "...", "title": "...",
//        "screenshot": "OUT_DIR/screenshot.png", "nonblank": bool,
//        "distinct_colors": N, "file_counts": {...} | null,
//        "file_error": null | "...", "gl": "<WebGL renderer string>"}
//     counts come from <pre id="scanplan-counts">; nonblank is computed by
//     decoding the PNG (8-bit RGB/RGBA, filters 0-4) and sampling the part of
//     the window right of the layer panel (the panel is HTML, not WebGL): more
//     than 8 distinct colours and not every sampled pixel equal to the most
//     common (background) colour;
//  4. exits 0 when the http counts were read and the screenshot is nonblank,
//     1 otherwise (reason in "error"), 2 on bad usage. Chromium and the
//     server are always stopped, temp profiles removed; the whole run is
//     bounded by a 57 s deadline.
import { spawn } from 'node:child_process';
import { createReadStream, existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, statSync } from 'node:fs';
import { createServer } from 'node:http';
import { tmpdir } from 'node:os';
import { extname, join, resolve, sep } from 'node:path';
import { pathToFileURL } from 'node:url';
import { inflateSync } from 'node:zlib';

const WINDOW = [1024, 768];
const DEADLINE_MS = 57000;
const RUN_TIMEOUT_MS = 20000;
const VIRTUAL_TIME_MS = 10000;
// WebGL in software: ANGLE on SwiftShader. --enable-unsafe-swiftshader keeps
// the SwiftShader WebGL fallback that newer Chromium only gives on request.
const CHROMIUM_FLAGS = [
  '--headless', '--no-sandbox', '--disable-gpu',
  `--window-size=${WINDOW[0]},${WINDOW[1]}`,
  '--use-gl=angle', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
  '--hide-scrollbars', '--mute-audio', '--no-first-run', '--no-default-browser-check',
  '--disable-extensions', '--disable-background-networking', '--disable-sync',
  '--disable-component-update', '--disable-dev-shm-usage',
  `--virtual-time-budget=${VIRTUAL_TIME_MS}`,
];
const TYPES = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8', '.css': 'text/css; charset=utf-8',
  '.json': 'application/json', '.jpg': 'image/jpeg', '.jpeg': 'image/jpeg',
  '.png': 'image/png', '.svg': 'image/svg+xml', '.glb': 'model/gltf-binary',
  '.bin': 'application/octet-stream', '.ico': 'image/x-icon',
};

const started = Date.now();
const result = {
  counts: null, error: null, title: null, screenshot: null, nonblank: false,
  distinct_colors: 0, file_counts: null, file_error: null, gl: null,
};
const children = new Set();
const profiles = new Set();
let server = null;
let finished = false;

function usage(msg) {
  process.stderr.write(`capture.mjs: ${msg}\nusage: node capture.mjs PAGE_DIR OUT_DIR [--chromium PATH]\n`);
  process.exit(2);
}

function parseArgs(argv) {
  const pos = [];
  let chromium = 'chromium';
  for (let i = 0; i < argv.length; ++i) {
    if (argv[i] === '--chromium') {
      if (i + 1 >= argv.length) usage('--chromium needs a PATH');
      chromium = argv[++i];
    } else if (argv[i].startsWith('--chromium=')) {
      chromium = argv[i].slice('--chromium='.length);
    } else if (argv[i].startsWith('--')) {
      usage(`unknown option ${argv[i]}`);
    } else {
      pos.push(argv[i]);
    }
  }
  if (pos.length !== 2) usage('expected PAGE_DIR and OUT_DIR');
  return { pageDir: resolve(pos[0]), outDir: resolve(pos[1]), chromium };
}

function cleanup() {
  for (const c of children) {
    try { process.kill(-c.pid, 'SIGKILL'); } catch { /* gone */ }
  }
  children.clear();
  if (server) { server.closeAllConnections?.(); server.close(); server = null; }
  for (const p of profiles) rmSync(p, { recursive: true, force: true });
  profiles.clear();
}

function finish(code) {
  if (finished) return;
  finished = true;
  cleanup();
  process.stdout.write(JSON.stringify(result) + '\n');
  process.exitCode = code;
  // Exit even if something (a stuck socket) still holds the loop.
  setTimeout(() => process.exit(code), 200).unref();
}

// ------------------------------------------------------------ http server

function startServer(root) {
  return new Promise((resolveP, reject) => {
    const srv = createServer((req, res) => {
      let path;
      try {
        path = decodeURIComponent(new URL(req.url, 'http://x').pathname);
      } catch {
        res.writeHead(400).end('bad request');
        return;
      }
      if (path.endsWith('/')) path += 'index.html';
      const file = resolve(root, '.' + path);
      if ((file !== root && !file.startsWith(root + sep)) || !existsSync(file) ||
          !statSync(file).isFile()) {
        res.writeHead(404, { 'Content-Type': 'text/plain' }).end('not found');
        return;
      }
      res.writeHead(200, {
        'Content-Type': TYPES[extname(file).toLowerCase()] || 'application/octet-stream',
        'Cache-Control': 'no-store',
      });
      if (req.method === 'HEAD') { res.end(); return; }
      createReadStream(file).pipe(res);
    });
    srv.on('error', reject);
    srv.listen(0, '127.0.0.1', () => resolveP(srv));
  });
}

// --------------------------------------------------------------- chromium

// Runs chromium once; resolves {code, stdout, stderr, timedOut}.
function runChromium(bin, extra, url) {
  const left = DEADLINE_MS - (Date.now() - started) - 2000;
  const timeoutMs = Math.max(1000, Math.min(RUN_TIMEOUT_MS, left));
  const profile = mkdtempSync(join(tmpdir(), 'scanplan-chromium-'));
  profiles.add(profile);
  return new Promise((resolveP) => {
    const args = [...CHROMIUM_FLAGS, `--user-data-dir=${profile}`, ...extra, url];
    let stdout = '', stderr = '', timedOut = false;
    let child;
    try {
      child = spawn(bin, args, { detached: true, stdio: ['ignore', 'pipe', 'pipe'] });
    } catch (e) {
      resolveP({ code: -1, stdout, stderr: String(e), timedOut });
      return;
    }
    children.add(child);
    child.stdout.on('data', (d) => { stdout += d; });
    child.stderr.on('data', (d) => { stderr += d; if (stderr.length > 200000) stderr = stderr.slice(-100000); });
    const timer = setTimeout(() => {
      timedOut = true;
      try { process.kill(-child.pid, 'SIGKILL'); } catch { /* gone */ }
    }, timeoutMs);
    const done = (code, err) => {
      clearTimeout(timer);
      // Kill any helper process left in chromium's process group.
      try { process.kill(-child.pid, 'SIGKILL'); } catch { /* gone */ }
      children.delete(child);
      rmSync(profile, { recursive: true, force: true });
      profiles.delete(profile);
      resolveP({ code, stdout, stderr: err ? `${stderr}\n${err}` : stderr, timedOut });
    };
    child.on('error', (e) => done(-1, e.message));
    child.on('close', (code) => done(code));
  });
}

function unescapeHtml(s) {
  return s.replace(/&(quot|amp|lt|gt|#39|#x27|nbsp);/g, (m, e) =>
    ({ quot: '"', amp: '&', lt: '<', gt: '>', '#39': "'", '#x27': "'", nbsp: '\u00a0' })[e]);
}

function preElement(dom, id) {
  const m = dom.match(new RegExp(`<pre\\b([^>]*\\bid="${id}"[^>]*)>([\\s\\S]*?)</pre>`));
  if (!m) return null;
  const attrs = {};
  for (const a of m[1].matchAll(/([\w-]+)="([^"]*)"/g)) attrs[a[1]] = unescapeHtml(a[2]);
  return { attrs, text: unescapeHtml(m[2]) };
}

function stderrTail(r) {
  const lines = r.stderr.split('\n').filter((l) => l && !/dbus|Fontconfig|GL Driver Message/.test(l));
  return lines.slice(-3).join(' | ').slice(0, 600);
}

// Reads the page state out of a --dump-dom run. Returns {counts, error, title, attrs}.
function readDom(r, what) {
  if (r.code !== 0 && !r.stdout) {
    const why = r.timedOut ? 'timed out' : `exited with ${r.code}`;
    return { error: `${what}: chromium ${why}: ${stderrTail(r)}` };
  }
  const dom = r.stdout;
  const t = dom.match(/<title>([\s\S]*?)<\/title>/);
  const title = t ? unescapeHtml(t[1]) : null;
  const err = preElement(dom, 'scanplan-error');
  if (err && err.text.trim()) return { title, error: `${what}: page error: ${err.text.trim()}` };
  if (!title || !title.endsWith(' [ready]')) {
    return { title, error: `${what}: page not ready (title ${JSON.stringify(title)}); ` +
      'hint: is data.js there, did viewer.js load, is WebGL available?' };
  }
  const pre = preElement(dom, 'scanplan-counts');
  if (!pre) return { title, error: `${what}: no <pre id="scanplan-counts"> in the DOM` };
  try {
    return { title, counts: JSON.parse(pre.text), attrs: pre.attrs, error: null };
  } catch (e) {
    return { title, error: `${what}: #scanplan-counts is not JSON: ${e.message}` };
  }
}

// -------------------------------------------------------------------- PNG

// Decodes an 8-bit RGB/RGBA, non-interlaced PNG: {width, height, channels, pixels}.
function decodePng(buf) {
  const sig = [137, 80, 78, 71, 13, 10, 26, 10];
  if (buf.length < 8 || sig.some((b, i) => buf[i] !== b)) throw new Error('not a PNG file');
  let off = 8, width = 0, height = 0, depth = 0, ctype = 0, interlace = 0;
  const idat = [];
  while (off + 8 <= buf.length) {
    const len = buf.readUInt32BE(off);
    const type = buf.toString('latin1', off + 4, off + 8);
    const data = buf.subarray(off + 8, off + 8 + len);
    if (type === 'IHDR') {
      width = data.readUInt32BE(0); height = data.readUInt32BE(4);
      depth = data[8]; ctype = data[9]; interlace = data[12];
    } else if (type === 'IDAT') {
      idat.push(data);
    } else if (type === 'IEND') {
      break;
    }
    off += 12 + len;
  }
  if (depth !== 8 || (ctype !== 2 && ctype !== 6) || interlace !== 0) {
    throw new Error(`unsupported PNG (bit depth ${depth}, colour type ${ctype}, interlace ${interlace}); ` +
                    'only 8-bit RGB/RGBA without interlace');
  }
  const ch = ctype === 6 ? 4 : 3;
  const raw = inflateSync(Buffer.concat(idat));
  const stride = width * ch;
  if (raw.length < height * (stride + 1)) throw new Error('PNG image data is truncated');
  const px = Buffer.alloc(height * stride);
  for (let y = 0; y < height; ++y) {
    const f = raw[y * (stride + 1)];
    const src = y * (stride + 1) + 1;
    const row = y * stride, prev = row - stride;
    for (let x = 0; x < stride; ++x) {
      const a = x >= ch ? px[row + x - ch] : 0;
      const b = y > 0 ? px[prev + x] : 0;
      const c = x >= ch && y > 0 ? px[prev + x - ch] : 0;
      let v = raw[src + x];
      switch (f) {
        case 0: break;
        case 1: v += a; break;
        case 2: v += b; break;
        case 3: v += (a + b) >> 1; break;
        case 4: {
          const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c);
          v += pa <= pb && pa <= pc ? a : (pb <= pc ? b : c);
          break;
        }
        default: throw new Error(`PNG row ${y} has unknown filter type ${f}`);
      }
      px[row + x] = v & 255;
    }
  }
  return { width, height, channels: ch, pixels: px };
}

// Samples every 2nd pixel of every 2nd row with x >= x0 (the WebGL canvas
// right of the panel). Returns {distinct, nonblank}.
function pixelStats(img, x0) {
  const { width, height, channels, pixels } = img;
  const start = x0 < width - 16 ? x0 : 0;
  const hist = new Map();
  let n = 0;
  for (let y = 0; y < height; y += 2) {
    for (let x = start; x < width; x += 2) {
      const i = (y * width + x) * channels;
      const key = (pixels[i] << 16) | (pixels[i + 1] << 8) | pixels[i + 2];
      hist.set(key, (hist.get(key) || 0) + 1);
      ++n;
    }
  }
  let bg = 0;
  for (const v of hist.values()) bg = Math.max(bg, v);
  return { distinct: hist.size, nonblank: hist.size > 8 && bg < n };
}

// ------------------------------------------------------------------- main

async function main() {
  const { pageDir, outDir, chromium } = parseArgs(process.argv.slice(2));
  if (!existsSync(join(pageDir, 'index.html'))) {
    result.error = `${join(pageDir, 'index.html')}: no such file; hint: run node viewer/build.mjs PAGE_DIR ` +
                   'and put data.js next to it';
    finish(1);
    return;
  }
  mkdirSync(outDir, { recursive: true });
  const shot = join(outDir, 'screenshot.png');
  rmSync(shot, { force: true });
  result.screenshot = shot;
  const errors = [];

  server = await startServer(pageDir);
  const url = `http://127.0.0.1:${server.address().port}/index.html`;

  const dom = readDom(await runChromium(chromium, ['--dump-dom'], url), 'http');
  result.title = dom.title ?? null;
  if (dom.error) errors.push(dom.error);
  else result.counts = dom.counts;
  if (dom.attrs) result.gl = dom.attrs['data-gl'] ?? null;
  const panelRight = dom.attrs ? parseInt(dom.attrs['data-panel-right'] || '0', 10) || 0 : 0;

  const sr = await runChromium(chromium, [`--screenshot=${shot}`], url);
  if (!existsSync(shot)) {
    errors.push(`screenshot: chromium wrote no ${shot} (${sr.timedOut ? 'timed out' : `exit ${sr.code}`}): ` +
                stderrTail(sr));
  } else {
    try {
      const img = decodePng(readFileSync(shot));
      const st = pixelStats(img, Math.round(panelRight * img.width / WINDOW[0]));
      result.distinct_colors = st.distinct;
      result.nonblank = st.nonblank;
      if (!st.nonblank) errors.push(`screenshot: blank (${st.distinct} distinct colours right of the panel)`);
    } catch (e) {
      errors.push(`screenshot: ${shot}: ${e.message}`);
    }
  }
  server.closeAllConnections?.();
  server.close();
  server = null;

  const fdom = readDom(await runChromium(chromium, ['--dump-dom'],
                                         pathToFileURL(join(pageDir, 'index.html')).href), 'file');
  result.file_counts = fdom.counts ?? null;
  result.file_error = fdom.error ?? null;

  result.error = errors.length ? errors.join('; ') : null;
  finish(result.counts && result.nonblank ? 0 : 1);
}

const watchdog = setTimeout(() => {
  result.error = `capture.mjs: gave up after ${DEADLINE_MS / 1000} s` + (result.error ? `; ${result.error}` : '');
  finish(1);
}, DEADLINE_MS);
watchdog.unref();
for (const sig of ['SIGINT', 'SIGTERM']) {
  process.on(sig, () => { result.error = `capture.mjs: killed by ${sig}`; finish(1); });
}
main().catch((e) => {
  result.error = `capture.mjs: ${e && e.stack ? e.stack.split('\n')[0] : e}`;
  finish(1);
});
