# The whole suite again under AddressSanitizer + UndefinedBehaviorSanitizer (with LeakSanitizer).
set -euo pipefail
cmake -S . -B build/asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEGOMAP_WERROR=ON -DEGOMAP_SANITIZE=ON \
  -DEGOMAP_BUILD_BENCH=OFF > /dev/null
cmake --build build/asan -j "$EGOMAP_JOBS"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build/asan --output-on-failure -j "$EGOMAP_JOBS"
