// node viewer/build.mjs OUTDIR
// Bundles src/main.js (three.js included from node_modules) into
// OUTDIR/viewer.js as one classic minified IIFE script, no source map, and
// copies index.html and style.css next to it. The output is deterministic:
// the same sources give byte-identical files. data.js is not written here
// (scanplan view writes it; testdata/data.js is a sample).
import * as esbuild from 'esbuild';
import { copyFileSync, mkdirSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const out = process.argv[2];
if (!out || process.argv.length > 3) {
  console.error('usage: node build.mjs OUTDIR');
  process.exit(2);
}
const outDir = resolve(out);
mkdirSync(outDir, { recursive: true });
try {
  await esbuild.build({
    absWorkingDir: here,
    entryPoints: [join(here, 'src/main.js')],
    outfile: join(outDir, 'viewer.js'),
    bundle: true,
    format: 'iife',
    platform: 'browser',
    target: ['es2020'],
    minify: true,
    sourcemap: false,
    legalComments: 'eof',
    charset: 'utf8',
    logLevel: 'warning',
    define: { 'process.env.NODE_ENV': '"production"' },
  });
} catch (e) {
  console.error(`build.mjs: esbuild failed: ${e.message}`);
  process.exit(1);
}
for (const f of ['index.html', 'style.css']) copyFileSync(join(here, f), join(outDir, f));
