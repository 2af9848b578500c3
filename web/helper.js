// quadlab's helper worker: the page's own module, which fits a share of each
// round of a diagnosis's candidates on a second core (src/app/helper.rs).
// The first message names the module and its wasm ({"module", "wasm"}: the
// page's file names carry Trunk's hashes); every later one is passed to the
// module's helper_message, whose answer is posted back. Messages are
// handled one after the other, in order, even while the module loads.
let module = null;
let queue = Promise.resolve();
self.onmessage = (e) => {
  queue = queue.then(async () => {
    if (module === null) {
      const urls = JSON.parse(e.data);
      const m = await import(urls.module);
      await m.default({ module_or_path: urls.wasm });
      module = m;
      return;
    }
    self.postMessage(module.helper_message(e.data));
  }).catch((err) => {
    self.postMessage(JSON.stringify({ error: `helper worker: ${err}` }));
  });
};
