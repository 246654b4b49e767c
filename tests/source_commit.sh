#!/usr/bin/env bash
# cmake/source_commit.cmake: in a git checkout the commit git names (with
# -modified exactly when the program's tracked sources differ from it),
# outside one "unknown"; and the built program reports what it was built with.
set -u
src="$1"; bin="$2"
fails=0
expect() { local what="$1"; shift; if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; fails=$((fails + 1)); fi; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cmake -DSRC="$tmp" -DOUT="$tmp/outside.c" -P "$src/cmake/source_commit.cmake"
expect "outside a checkout: unknown" grep -qF 'idm_source_commit[] = "unknown";' "$tmp/outside.c"
if git -C "$src" rev-parse HEAD >/dev/null 2>&1; then
    want=$(git -C "$src" rev-parse --short=12 HEAD)
    git -C "$src" diff --quiet HEAD -- src include cmake CMakeLists.txt || want="$want-modified"
    cmake -DSRC="$src" -DOUT="$tmp/here.c" -P "$src/cmake/source_commit.cmake"
    expect "in the checkout: $want" grep -qF "idm_source_commit[] = \"$want\";" "$tmp/here.c"
    # a throwaway repository: clean, then a tracked source changed, then docs only changed
    r="$tmp/repo"; mkdir -p "$r/src" "$r/docs"; echo a >"$r/src/x.c"; echo a >"$r/docs/d.md"
    git -C "$r" init -q && git -C "$r" add . &&
        git -C "$r" -c user.name=t -c user.email=t@t commit -q -m init
    head=$(git -C "$r" rev-parse --short=12 HEAD)
    cmake -DSRC="$r" -DOUT="$tmp/r.c" -P "$src/cmake/source_commit.cmake"
    expect "clean: the bare commit" grep -qF "\"$head\";" "$tmp/r.c"
    echo b >"$r/docs/d.md"
    cmake -DSRC="$r" -DOUT="$tmp/r.c" -P "$src/cmake/source_commit.cmake"
    expect "docs changed: still the bare commit" grep -qF "\"$head\";" "$tmp/r.c"
    echo b >"$r/src/x.c"
    cmake -DSRC="$r" -DOUT="$tmp/r.c" -P "$src/cmake/source_commit.cmake"
    expect "a source changed: -modified" grep -qF "\"$head-modified\";" "$tmp/r.c"
fi
built=$(sed -nE 's/.*"(.*)";/\1/p' "$(dirname "$bin")/generated/source_commit.c" 2>/dev/null)
expect "impactdem --version names the commit it was built with" \
    grep -qF "(source commit $built)" <<<"$("$bin" --version)"
echo "$fails failed"
test "$fails" -eq 0
