// A static file server for the built page (scripts/web.sh): `node serve.mjs DIR [PORT]`.
// Serves DIR on http://localhost:PORT (default 8080; 0: any free port, printed) with the MIME types the page needs
// (application/wasm lets the browser compile the module while it downloads); nothing else.
import { createServer } from 'node:http';
import { readFile, stat } from 'node:fs/promises';
import path from 'node:path';

const [dirArg, portArg = '8080'] = process.argv.slice(2);
if (!dirArg || !/^\d+$/.test(portArg) || +portArg > 65535) {
  console.error('usage: node serve.mjs DIR [PORT]   (PORT 0..65535, default 8080; 0 = any free port)');
  process.exit(2);
}
const root = path.resolve(dirArg);
const types = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8', '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8', '.wasm': 'application/wasm', '.json': 'application/json', '.toml': 'text/plain',
  '.png': 'image/png', '.svg': 'image/svg+xml', '.ico': 'image/x-icon',
};
const server = createServer(async (req, res) => {
  try {
    let rel = decodeURIComponent(new URL(req.url, 'http://localhost').pathname);
    if (rel.endsWith('/')) rel += 'index.html';
    const file = path.join(root, path.normalize(rel));
    if (!file.startsWith(root + path.sep)) throw Object.assign(new Error('outside'), { code: 'ENOENT' });
    if (!(await stat(file)).isFile()) throw Object.assign(new Error('not a file'), { code: 'ENOENT' });
    const body = await readFile(file);
    res.writeHead(200, { 'Content-Type': types[path.extname(file)] ?? 'application/octet-stream',
                         'Cache-Control': 'no-cache' });
    res.end(body);
  } catch (e) {
    res.writeHead(e.code === 'ENOENT' ? 404 : 500, { 'Content-Type': 'text/plain' });
    res.end(e.code === 'ENOENT' ? 'not found\n' : 'server error\n');
  }
});
server.on('error', (e) => {
  console.error(`serve.mjs: cannot listen on localhost:${portArg}: ${e.message}`);
  process.exit(1);
});
server.listen(+portArg, 'localhost', () => console.log(`serving ${root} at http://localhost:${server.address().port}/`));
