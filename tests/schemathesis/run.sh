#!/bin/sh
# schemathesis with every check against a running reachguard at $1 (e.g.
# http://127.0.0.1:50051), scoped by schemathesis.toml beside this script.
# Waits until the service is ready (the first start builds the cell table).
set -eu
base="${1:?usage: run.sh BASE_URL}"
here="$(cd "$(dirname "$0")" && pwd)"
i=0
until python3 -c "import sys,urllib.request; sys.exit(0 if urllib.request.urlopen(sys.argv[1] + '/readyz', timeout=2).status == 200 else 1)" "$base" 2>/dev/null; do
  i=$((i + 1))
  [ "$i" -lt 600 ] || { echo "the service at $base did not become ready" >&2; exit 1; }
  sleep 0.2
done
exec python3 -m schemathesis.cli --config-file "$here/schemathesis.toml" run "$base/v1/openapi.json" \
  --max-examples "${ST_MAX_EXAMPLES:-60}" --workers 2 --seed "${ST_SEED:-1}" \
  --request-timeout 10 --no-color
