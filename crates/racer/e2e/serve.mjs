// A tiny static file server for the browser build, on 127.0.0.1 only.
// As a program: node serve.mjs DIR [PORT]   (PORT 0 or absent: 8080)
import http from "node:http";
import fs from "node:fs";
import path from "node:path";
import { fileURLToPath } from "node:url";

const types = { ".html": "text/html", ".js": "text/javascript", ".wasm": "application/wasm" };

/// Serve the files directly inside `dir` (no subfolders) on 127.0.0.1:`port` (0: any free port).
/// Resolves to the listening server.
export function serve(dir, port) {
  const server = http.createServer((req, res) => {
    const name = path.basename(new URL(req.url, "http://x").pathname) || "index.html";
    const file = path.join(dir, name);
    if (!fs.existsSync(file) || !fs.statSync(file).isFile()) {
      res.writeHead(404).end();
      return;
    }
    res.writeHead(200, { "content-type": types[path.extname(name)] || "application/octet-stream" });
    fs.createReadStream(file).pipe(res);
  });
  return new Promise((ok) => server.listen(port, "127.0.0.1", () => ok(server)));
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  const dir = process.argv[2];
  if (!dir) {
    console.error("usage: node serve.mjs DIR [PORT]");
    process.exit(2);
  }
  const server = await serve(dir, Number(process.argv[3] || 8080));
  console.log(`serving ${dir} at http://127.0.0.1:${server.address().port}/ (Ctrl-C to stop)`);
}
