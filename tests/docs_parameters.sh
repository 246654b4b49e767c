#!/usr/bin/env bash
# docs/parameters.md documents every key the program accepts: each section.key
# that `impactdem config` prints must have its row, and the page must not
# document a key the program does not have (a renamed or removed one).
set -u
bin=$1 page=$2
fail=0
keys=$("$bin" config | awk '/^\[/{ s = substr($0, 2, length($0) - 2) } /^[a-z0-9_]+ = /{ print s "." $1 }')
[ -n "$keys" ] || { echo "FAIL: impactdem config printed no keys"; exit 1; }
for k in $keys; do
    grep -q "^| \`$k\` |" "$page" || { echo "FAIL: $k is not documented in $page"; fail=1; }
done
for k in $(sed -n 's/^| `\([a-z0-9_]*\.[a-z0-9_]*\)` |.*/\1/p' "$page"); do
    printf '%s\n' "$keys" | grep -qx "$k" || { echo "FAIL: $page documents $k, which impactdem config does not print"; fail=1; }
done
exit $fail
