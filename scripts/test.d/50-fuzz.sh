# libFuzzer: every target (glTF, BVH, LoadAsset -> character -> retarget, measurements,
# calibration and mapping JSON) for 60 s with ASan + UBSan, seeded from assets/, tests/corpus/
# and ../shared/data; fails on the first crash, leak, timeout or abort (docs/hardening.md).
set -euo pipefail
scripts/fuzz "${EGOMAP_FUZZ_SECONDS:-60}"
