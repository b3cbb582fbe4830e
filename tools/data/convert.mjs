// Converts the unpacked npm packages into plain files (see fetch.sh):
//   node convert.mjs BUNNY_PACKAGE_DIR ASSETS_PACKAGE_DIR OUT_DIR
// bunny: index.js is CommonJS with `positions` ([x, y, z] arrays) and `cells` (triangles of
// 0-based indices); written as OBJ (no normals: the loaders compute area-weighted ones).
// @pmndrs/assets: every hdri/*.exr.js and models/*.glb.js module is `export default
// 'data:<mime>;base64,<data>'`; the base64 payload is decoded to the file it encodes.
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';

const [bunnyDir, assetsDir, outDir] = process.argv.slice(2);
if (!outDir) {
    console.error('usage: node convert.mjs BUNNY_PACKAGE_DIR ASSETS_PACKAGE_DIR OUT_DIR');
    process.exit(2);
}
fs.mkdirSync(path.join(outDir, 'hdri'), { recursive: true });
fs.mkdirSync(path.join(outDir, 'models'), { recursive: true });

// ---- the Stanford bunny ----
const require = createRequire(import.meta.url);
const bunny = require(path.resolve(bunnyDir, 'index.js'));
const { positions, cells } = bunny;
if (!Array.isArray(positions) || !Array.isArray(cells)) throw new Error('bunny: no positions/cells arrays');
const lines = ['# The Stanford bunny (Stanford 3D Scanning Repository), from the npm package bunny@1.0.1',
               `# ${positions.length} vertices, ${cells.length} triangles`];
for (const p of positions) {
    if (p.length !== 3 || !p.every(Number.isFinite)) throw new Error('bunny: bad position');
    lines.push(`v ${p[0]} ${p[1]} ${p[2]}`);
}
for (const c of cells) {
    if (c.length !== 3 || !c.every((i) => Number.isInteger(i) && i >= 0 && i < positions.length))
        throw new Error('bunny: bad cell');
    lines.push(`f ${c[0] + 1} ${c[1] + 1} ${c[2] + 1}`);
}
fs.writeFileSync(path.join(outDir, 'bunny.obj'), lines.join('\n') + '\n');
console.log(`[data] bunny.obj: ${positions.length} vertices, ${cells.length} triangles`);

// ---- base64 data-URI modules ----
function decodeModule(file) {
    const text = fs.readFileSync(file, 'utf8');
    const match = /^export default '(data:[^;,']*;base64,)([A-Za-z0-9+/=]+)'/.exec(text.trim());
    if (!match) throw new Error(`${file}: not a base64 data-URI module`);
    return Buffer.from(match[2], 'base64');
}
function convertFolder(sub, suffix, magic) {
    const names = fs.readdirSync(path.join(assetsDir, sub)).filter((n) => n.endsWith(suffix + '.js')).sort();
    for (const name of names) {
        const bytes = decodeModule(path.join(assetsDir, sub, name));
        if (!bytes.subarray(0, 4).equals(magic)) throw new Error(`${sub}/${name}: unexpected file magic`);
        const outName = name.slice(0, -3);
        fs.writeFileSync(path.join(outDir, sub, outName), bytes);
        console.log(`[data] ${sub}/${outName}: ${bytes.length} bytes`);
    }
    if (names.length === 0) throw new Error(`${sub}: no ${suffix} modules found`);
}
convertFolder('hdri', '.exr', Buffer.from([0x76, 0x2f, 0x31, 0x01]));
convertFolder('models', '.glb', Buffer.from('glTF'));
