# The demo page in Debian's headless Chromium (playwright-core, SwiftShader WebGL), served from
# build/wasm/dist (stage 30). Saves artifacts/demo.png.
set -euo pipefail
[ -f build/wasm/dist/egomap_wasm.mjs ] || scripts/build-wasm --target egomap_wasm --target egomap_wasm_wrapper
node --test --test-concurrency=1 tests/browser/
