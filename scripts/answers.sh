#!/usr/bin/env bash
# The answers of one build, for a byte diff against another's (BENCHMARKS.md,
# "The answers must not move"): serves with BIN on PORT (a table of its own in
# a temporary directory, deadline 60 s so that load cannot time a request
# out), sends every recorded request (config/loadtest/*.jsonl) and the example
# (config/requests/example.json) over REST, each without and with sets, and
# writes one JSON line per answer to OUT, `compute_us` removed.
#
#   scripts/answers.sh BIN OUT [PORT=50071]
#   cmp before.jsonl after.jsonl
#
# Run from the repository root. Needs curl and python3.
set -euo pipefail
bin=${1:?usage: scripts/answers.sh BIN OUT [PORT]}
out=${2:?usage: scripts/answers.sh BIN OUT [PORT]}
port=${3:-50071}
tdir=$(mktemp -d)
"$bin" serve --listen "127.0.0.1:$port" --table "$tdir/t.rgcells" \
  --set server.deadline_ms=60000 > "$tdir/log" 2>&1 &
pid=$!
trap 'kill $pid 2>/dev/null || true; rm -rf "$tdir"' EXIT
for _ in $(seq 1 600); do
  curl -sf "http://127.0.0.1:$port/readyz" >/dev/null && break
  sleep 0.2
done
curl -sf "http://127.0.0.1:$port/readyz" >/dev/null || { echo "not ready:"; cat "$tdir/log"; exit 1; }
python3 - "http://127.0.0.1:$port" "$out" <<'PY'
import glob, json, sys, urllib.error, urllib.request
base, out = sys.argv[1], sys.argv[2]
reqs = []
for f in sorted(glob.glob('config/loadtest/*.jsonl')):
    for line in open(f):
        if line.startswith('#') or not line.strip():
            continue
        reqs.append(json.loads(line)['request'])
reqs.append(json.load(open('config/requests/example.json')))
n = 0
with open(out, 'w') as o:
    for with_sets in (False, True):
        for r in reqs:
            r = dict(r)
            r['options'] = dict(r.get('options') or {}, include_sets=with_sets)
            req = urllib.request.Request(base + '/v1/verify', data=json.dumps(r).encode(),
                                         headers={'content-type': 'application/json'})
            try:
                with urllib.request.urlopen(req, timeout=60) as resp:
                    a = json.load(resp)
            except urllib.error.HTTPError as e:
                a = {'http_error': e.code, 'body': e.read().decode()}
            a.pop('compute_us', None)
            o.write(json.dumps(a, sort_keys=True) + '\n')
            n += 1
print(n, 'answers written to', out)
PY
