#!/usr/bin/env bash
# Local sweeps go bed by bed, the cheaper bed per run first, each bed prepared
# when its first run comes up (order.ini lists the dearer bed first): with one
# worker the log must read bed small, its runs, bed big, its run; with two
# workers every run still finishes and each bed is prepared once.
set -u
bin="$1"; here="$(cd "$(dirname "$0")" && pwd)"
. "$here/common.sh"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
"$bin" sweep "$here/order.ini" --out "$tmp/one" >"$tmp/log" 2>&1; rc=$?
expect "one worker exits 0 (got $rc)" test "$rc" -eq 0
line() { grep -n -m1 -- "$1" "$tmp/log" | cut -d: -f1; }
small_bed=$(line "bed w32_h12.5_s1: preparing") big_bed=$(line "bed w40_h11_s1: preparing")
small_run=$(line "run d4_rho1_v0.6_x0.5_s1: delta") big_run=$(line "run d5_rho1_v0.3_x0.5_s1: delta")
if [ -n "$small_bed" ] && [ -n "$big_bed" ] && [ -n "$small_run" ] && [ -n "$big_run" ] &&
   [ "$small_bed" -lt "$small_run" ] && [ "$small_run" -lt "$big_bed" ] && [ "$big_bed" -lt "$big_run" ]; then
    ok
else
    bad "order: small bed at line ${small_bed:-?}, its run ${small_run:-?}, big bed ${big_bed:-?}, its run ${big_run:-?}"
    cat "$tmp/log"
fi
expect "one worker: 2 beds prepared" test "$(json_num "$tmp/one/sweep.json" beds_prepared)" = 2
"$bin" sweep "$here/order.ini" --out "$tmp/two" --workers 2 >"$tmp/log2" 2>&1; rc=$?
expect "two workers exit 0 (got $rc)" test "$rc" -eq 0
expect "two workers: 3 done" test "$(json_num "$tmp/two/sweep.json" done)" = 3
expect "two workers: 2 beds prepared" test "$(json_num "$tmp/two/sweep.json" beds_prepared)" = 2
expect "two workers: each bed prepared once" test "$(grep -c ': preparing' "$tmp/log2")" -eq 2
expect "no claims left" test ! -e "$tmp/two/claims"
for r in d5_rho1_v0.3_x0.5_s1 d4_rho1_v0.3_x0.5_s1 d4_rho1_v0.6_x0.5_s1; do
    expect "$r: same series with 1 and 2 workers" cmp -s "$tmp/one/runs/$r/series.csv" "$tmp/two/runs/$r/series.csv"
done
finish
