# Native Release build with -Wall -Wextra -Wpedantic -Werror, then the whole GoogleTest suite.
set -euo pipefail
cmake -S . -B build/native -DCMAKE_BUILD_TYPE=Release -DEGOMAP_WERROR=ON > /dev/null
cmake --build build/native -j "$EGOMAP_JOBS"
ctest --test-dir build/native --output-on-failure -j "$EGOMAP_JOBS"
