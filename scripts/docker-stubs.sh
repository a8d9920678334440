#!/bin/sh
# Writes a stub source file for every target the workspace's manifests need to
# exist, so that `cargo build` can compile the dependencies alone (the
# Dockerfile's cached dependency layer). Generated from the manifests, not
# kept by hand: a new `[[bench]]`, `[[bin]]`, `[[test]]` or `[[example]]` gets
# its stub without anyone touching the Dockerfile.
#
#   sh scripts/docker-stubs.sh            # in a directory holding the manifests
#   sh scripts/docker-stubs.sh --list     # print the paths only
#   sh scripts/docker-stubs.sh --clean    # remove the stubs again
#
# Rules (cargo's): an explicit target's file is its `path`, else
# benches/NAME.rs, src/bin/NAME.rs, tests/NAME.rs or examples/NAME.rs; a
# package always has src/lib.rs (if `[lib]` or the file exists upstream) and
# src/main.rs for its default binary. POSIX sh and awk only: the build image
# needs nothing else. `.ci/run` runs this script and the stub build exactly as
# the Dockerfile does.
set -eu

mode=write
case "${1:-}" in
    --list) mode=list ;;
    --clean) mode=clean ;;
    "") ;;
    *) echo "docker-stubs: unknown option $1 (--list, --clean)" >&2; exit 2 ;;
esac

# workspace members: "." and the ones in `members = [...]` of ./Cargo.toml
members=$(awk '
    /^\[workspace\]/ { ws = 1; next }
    /^\[/ { ws = 0 }
    ws && /members/ { on = 1 }
    on {
        line = $0
        while (match(line, /"[^"]*"/)) {
            print substr(line, RSTART + 1, RLENGTH - 2)
            line = substr(line, RSTART + RLENGTH)
        }
        if ($0 ~ /\]/) on = 0
    }
' Cargo.toml)
[ -n "$members" ] || members="."

for m in $members; do
    manifest="$m/Cargo.toml"
    [ -f "$manifest" ] || { echo "docker-stubs: $manifest not found" >&2; exit 1; }
    awk -v dir="$m" '
        function flush() {
            if (kind == "") return
            if (path == "") {
                if (kind == "lib") path = "src/lib.rs"
                else if (kind == "bin") path = (name == "" ? "src/main.rs" : "src/bin/" name ".rs")
                else if (kind == "bench") path = "benches/" name ".rs"
                else if (kind == "test") path = "tests/" name ".rs"
                else if (kind == "example") path = "examples/" name ".rs"
            }
            print kind, dir "/" path
            if (kind == "lib") lib = 1
            if (kind == "bin" && path == "src/main.rs") mainbin = 1
            kind = ""; name = ""; path = ""
        }
        /^\[\[bench\]\]/   { flush(); kind = "bench"; next }
        /^\[\[bin\]\]/     { flush(); kind = "bin"; next }
        /^\[\[test\]\]/    { flush(); kind = "test"; next }
        /^\[\[example\]\]/ { flush(); kind = "example"; next }
        /^\[lib\]/         { flush(); kind = "lib"; next }
        /^\[package\]/     { flush(); package = 1; next }
        /^\[/              { flush(); next }
        kind != "" && /^[ \t]*name[ \t]*=/ { v = $0; sub(/^[^"]*"/, "", v); sub(/".*$/, "", v); name = v }
        kind != "" && /^[ \t]*path[ \t]*=/ { v = $0; sub(/^[^"]*"/, "", v); sub(/".*$/, "", v); path = v }
        END {
            flush()
            # the default binary of a package, unless a [[bin]] names it already
            if (package && !mainbin) print "bin", dir "/src/main.rs"
        }
    ' "$manifest"
done | sed 's#/\./#/#; s#^\([a-z]*\) \./#\1 #' | sort -u | while read -r kind path; do
    case $mode in
        list) echo "$path"; continue ;;
        clean) rm -f "$path"; continue ;;
    esac
    mkdir -p "$(dirname "$path")"
    if [ "$kind" = "lib" ]; then
        : > "$path"
    else
        echo 'fn main() {}' > "$path"
    fi
done
