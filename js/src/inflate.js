// The embedded wasm modules' loader, shared by the package's entries: a module's gzipped bytes
// (base64) inflated with the platform's DecompressionStream (node 18, browsers since 2023).

/** The bytes of a gzipped module given as base64. */
export async function inflate(base64) {
  const text = atob(base64);
  const gzipped = new Uint8Array(text.length);
  for (let i = 0; i < text.length; i++) gzipped[i] = text.charCodeAt(i);
  const inflated = new Blob([gzipped]).stream().pipeThrough(new DecompressionStream("gzip"));
  return new Uint8Array(await new Response(inflated).arrayBuffer());
}

/** An init(): instantiates the module on its first call; every call returns the same promise. */
export function once(initBindings, base64) {
  let ready = null;
  return function init() {
    if (ready === null) {
      ready = inflate(base64)
        .then((bytes) => initBindings({ module_or_path: bytes }))
        .then(() => undefined);
    }
    return ready;
  };
}
