# Packaging (docs/packaging.md): the CMake package (install into a temporary prefix, then the tiny
# consumer in tests/consumer/ finds it with find_package(egomap), builds and runs), the npm package
# (scripts/build-npm -> build/npm/egomap-<version>.tgz), the three.js adapter under Node, and the
# packed tarball in a fresh Vite app run in headless Chromium (needs the npm registry).
set -euo pipefail
jobs="${EGOMAP_JOBS:-2}"
prefix="$(mktemp -d)"
trap 'rm -rf "$prefix"' EXIT
cmake -S . -B build/package -DEGOMAP_WERROR=ON -DEGOMAP_BUILD_TESTS=OFF -DEGOMAP_BUILD_BENCH=OFF \
  -DEGOMAP_BUILD_CLI=OFF > /dev/null
cmake --build build/package -j "$jobs" --target egomap
cmake --install build/package --prefix "$prefix/install" > /dev/null
for f in include/egomap/retargeter.h lib/libegomap.a lib/cmake/egomap/egomapConfig.cmake \
         lib/cmake/egomap/egomapConfigVersion.cmake lib/cmake/egomap/egomapTargets.cmake; do
  [ -f "$prefix/install/$f" ] || { echo "60-package: cmake --install did not install $f" >&2; exit 1; }
done
# Every installed public header compiles alone (it includes what it uses, and nothing it includes
# is missing from the install: no header of core/src leaks into the public API).
for header in "$prefix"/install/include/egomap/*.h; do
  name="$(basename "$header")"
  printf '#include "egomap/%s"\n' "$name" |
    "${CXX:-c++}" -std=c++17 -fsyntax-only -Wall -Wextra -Wpedantic -Werror \
      -DGLM_FORCE_XYZW_ONLY -DGLM_ENABLE_EXPERIMENTAL -I "$prefix/install/include" -x c++ - ||
    { echo "60-package: the installed egomap/$name does not compile alone" >&2; exit 1; }
done
cmake -S tests/consumer -B "$prefix/consumer" -DCMAKE_PREFIX_PATH="$prefix/install" > /dev/null
cmake --build "$prefix/consumer" -j "$jobs"
"$prefix/consumer/egomap_consumer" assets/characters/performer.glb assets/characters/child.glb
# The version file: 0.1.0 does not satisfy a request for 0.2 (SameMinorVersion).
if cmake -S tests/consumer -B "$prefix/consumer-0.2" -DCMAKE_PREFIX_PATH="$prefix/install" \
     -DEGOMAP_WANTED_VERSION=0.2 > "$prefix/consumer-0.2.log" 2>&1; then
  echo "60-package: find_package(egomap 0.2) accepted version 0.1.0" >&2
  exit 1
fi

scripts/build-npm
node --test --test-concurrency=1 tests/package/
