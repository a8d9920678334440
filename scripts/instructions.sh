#!/usr/bin/env bash
# Instructions per verify request, by function, for one case of
# benches/verify.rs: callgrind over N calls minus 0 calls on one thread, so the
# set-up (the cell table, the verifier) is subtracted. This VM has no hardware
# counters and a noisy wall clock; instruction counts are what to compare
# between two builds (docs/performance-log.md, "Speed step 2"; the method in
# BENCHMARKS.md, "What is measured and how").
#
#   scripts/instructions.sh verify_4_candidates_near [N=20] [BIN]
#
# BIN defaults to the newest release/deps/verify-* of cargo's target directory
# (build it with `cargo bench --bench verify --no-run`). Needs valgrind and
# python3.
set -euo pipefail
case_name=${1:?usage: scripts/instructions.sh CASE [N] [BIN]}
n=${2:-20}
target_dir=$(cargo metadata --format-version 1 --no-deps \
  | python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')
bin=${3:-$(ls -t "$target_dir"/release/deps/verify-* | grep -v '\.d$' | head -1)}
out=$(mktemp -d)
for calls in 0 "$n"; do
  RAYON_NUM_THREADS=1 BENCH_VERIFY_CALLS=$calls BENCH_VERIFY_CASE=$case_name \
    valgrind --tool=callgrind --callgrind-out-file="$out/cg.$calls" "$bin" >/dev/null 2>&1
  callgrind_annotate --auto=no --threshold=100 "$out/cg.$calls" > "$out/fn.$calls"
done
python3 - "$out" "$n" <<'PY'
import collections, re, sys
out, n = sys.argv[1], int(sys.argv[2])
def load(path):
    d = collections.Counter()
    for line in open(path):
        m = re.match(r'^\s*([0-9,]+)\s+\([^)]*\)\s+(.*)$', line)
        if not m or 'PROGRAM TOTALS' in line:
            continue
        name = re.sub(r'\s*\[[^\]]*\]\s*$', '', m.group(2))
        name = re.sub(r'^/rustc/[0-9a-f]+/library/', '', name)
        name = re.sub(r'^.*/registry/src/[^/]+/', '', name)
        d[name] += int(m.group(1).replace(',', ''))
    return d
a, b = load(f'{out}/fn.0'), load(f'{out}/fn.{n}')
diff = {k: (b[k] - a.get(k, 0)) / n for k in b}
total = sum(diff.values())
print(f'{total / 1e6:.2f} M instructions per request (exclusive, by function):')
for k, v in sorted(diff.items(), key=lambda x: -x[1])[:30]:
    print(f'{v / 1e3:9.1f} k {100 * v / total:5.1f} %  {k[:140]}')
PY
rm -rf "$out"
