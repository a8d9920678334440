#!/bin/sh
# Replays the Dockerfile's dependency stage outside Docker (no Docker engine
# runs here or in CI): copies what its COPY lines copy (those before
# `COPY . .`) into an empty directory and runs its RUN command there. The
# build shares the checkout's target directory, so only the stub crates and
# the build script compile. Cargo names the stub's artifacts like the real
# ones, so the script then touches the checkout's crate roots (as the
# Dockerfile's second stage does): the next real build recompiles them
# instead of taking the stubs for fresh.
#
#   sh scripts/docker-deps-check.sh
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# the stage-1 lines: from the first COPY to the line before `COPY . .`
stage=$(awk '/^COPY \. \./ { exit } /^(COPY|RUN)/ { on = 1 } on' "$root/Dockerfile")
echo "$stage" | grep -q '^RUN' || { echo "docker-deps-check: no RUN in the dependency stage" >&2; exit 1; }

# COPY src... dest (relative to the build context and WORKDIR)
echo "$stage" | awk '/^COPY/ { $1 = ""; print }' | while read -r line; do
    set -- $line
    dest=$(eval echo "\${$#}")
    n=$(($# - 1))
    i=1
    for src in "$@"; do
        [ $i -gt $n ] && break
        i=$((i + 1))
        case $dest in
            */|./) mkdir -p "$work/$dest"; cp -R "$root/$src" "$work/$dest" ;;
            *) mkdir -p "$(dirname "$work/$dest")"; cp -R "$root/$src" "$work/$dest" ;;
        esac
    done
done

# the RUN command with its continuation lines, as /bin/sh runs it
cmd=$(echo "$stage" | awk '
    /^RUN/ { on = 1; sub(/^RUN /, "") }
    on { more = /\\$/; sub(/\\$/, ""); printf "%s ", $0; if (!more) exit }')
echo "docker-deps-check: in $work:"
ls -R "$work" | head -40
echo "docker-deps-check: RUN $cmd"
cd "$work"
status=0
CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$root/target}" sh -ec "$cmd" || status=$?
cd "$root"
for f in build.rs $(sh scripts/docker-stubs.sh --list); do
    [ -f "$f" ] && touch "$f"
done
[ $status -eq 0 ] || { echo "docker-deps-check: the dependency stage fails" >&2; exit $status; }
echo "docker-deps-check: ok"
