# ThreadSanitizer: the library, the CLI and the thread tests alone (tests/retarget_many_test.cc,
# tests/cli_batch_test.cc) built with -fsanitize=thread and run: retargeters on their own threads,
# RetargetMany on 2 threads, characters built concurrently, `egomap batch --jobs 2`. Any data race
# fails the stage (TSan exits 66, and the CLI tests check the program's exit code). A probe with a
# known race first checks that this TSan reports races at all.
set -euo pipefail
probe_dir="$(mktemp -d)"
trap 'rm -rf "$probe_dir"' EXIT
printf '#include <thread>\nint x;\nint main() { std::thread t([] { x = 1; }); x = 2; t.join(); }\n' \
  > "$probe_dir/race.cc"
g++ -std=c++17 -fsanitize=thread -g -O1 "$probe_dir/race.cc" -o "$probe_dir/race"
if "$probe_dir/race" 2> "$probe_dir/race.log"; then
  echo "tsan: the race probe ran clean: ThreadSanitizer is not reporting races" >&2
  exit 1
fi
grep -q "ThreadSanitizer: data race" "$probe_dir/race.log"
# ccache, when installed, makes a rerun of the stage a matter of seconds.
launcher=()
if command -v ccache > /dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S . -B build/tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEGOMAP_WERROR=ON \
  -DEGOMAP_SANITIZE_THREAD=ON -DEGOMAP_BUILD_BENCH=OFF "${launcher[@]}" > /dev/null
cmake --build build/tsan -j "$EGOMAP_JOBS" --target egomap_cli --target egomap_thread_tests
TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 \
  build/tsan/tests/egomap_thread_tests --gtest_brief=1
