#!/usr/bin/env bash
# `egomap batch --shard K/N` driven by GNU parallel (docs/batch.md): three shards of one manifest
# run at once write every output exactly once (each shard does its own third), and a whole run
# afterwards finds everything done. Usage: batch_parallel_test.sh EGOMAP_BINARY REPOSITORY_ROOT
set -euo pipefail
egomap="$1"
root="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
manifest="$work/manifest.jsonl"
for m in hands_on_belly arms_crossed clapping; do
  for t in child alien; do
    printf '{"source": "%s/assets/motions/%s.glb", "target": "%s/assets/characters/%s.glb", "options": {"mode": "baseline"}}\n' \
      "$root" "$m" "$root" "$t"
  done
done > "$manifest"
parallel --will-cite --halt now,fail=1 \
  "$egomap" batch "$manifest" --out "$work/out" --jobs 1 --progress json --shard {}/3 \
  ::: 0 1 2 > "$work/shards.log"
summaries="$(grep '"event":"summary"' "$work/shards.log")"
[ "$(printf '%s\n' "$summaries" | wc -l)" -eq 3 ] || { echo "expected 3 summaries:"; cat "$work/shards.log"; exit 1; }
# Each shard did two lines, none failed or found another shard's output.
[ "$(printf '%s\n' "$summaries" | grep -c '"done":2,')" -eq 3 ] || { echo "$summaries"; exit 1; }
[ "$(printf '%s\n' "$summaries" | grep -c '"failed":0,')" -eq 3 ] || { echo "$summaries"; exit 1; }
[ "$(printf '%s\n' "$summaries" | grep -c '"skipped":0,')" -eq 3 ] || { echo "$summaries"; exit 1; }
[ "$(find "$work/out" -name '*.glb' | wc -l)" -eq 6 ] || { ls -l "$work/out"; exit 1; }
if find "$work/out" -name '*.tmp' | grep -q .; then echo "temporary files left"; exit 1; fi
all="$("$egomap" batch "$manifest" --out "$work/out" --progress json | tail -n 1)"
printf '%s\n' "$all" | grep -q '"done":0,' || { echo "$all"; exit 1; }
printf '%s\n' "$all" | grep -q '"skipped":6,' || { echo "$all"; exit 1; }
echo "batch_parallel_test: 3 shards under GNU parallel wrote the 6 outputs once"
