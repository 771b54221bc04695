# WebAssembly: the module built with Debian's Emscripten (scripts/build-wasm, also the GoogleTest
# suite compiled to wasm), then the Node tests: every asset loads, bad files give the native CLI's
# messages, native (build/native from stage 10) and wasm retargeting agree, gtest under Node.
set -euo pipefail
scripts/build-wasm
node --test --test-concurrency=1 tests/node/
