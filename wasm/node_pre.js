// --pre-js of the GoogleTest build: Emscripten 3.1.6 under Node >= 18 would fetch() the .wasm by
// its path and fail, so read the bytes from the file system here (the loader then uses them).
if (typeof process === 'object' && typeof require === 'function' && !Module['wasmBinary']) {
  Module['wasmBinary'] =
      require('fs').readFileSync(require('path').join(__dirname, 'egomap_tests_wasm.wasm'));
}
