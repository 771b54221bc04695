# The layering check, then the native Release build with -Wall -Wextra -Wpedantic -Werror and the
# whole GoogleTest suite.
set -euo pipefail
# No include in core/src goes up a layer (engine -> io, engine -> eval/generator, io -> cli, ...).
tools/check_layering
cmake -S . -B build/native -DCMAKE_BUILD_TYPE=Release -DEGOMAP_WERROR=ON > /dev/null
cmake --build build/native -j "$EGOMAP_JOBS"
ctest --test-dir build/native --output-on-failure -j "$EGOMAP_JOBS"
