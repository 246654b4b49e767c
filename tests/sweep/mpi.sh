#!/usr/bin/env bash
# The MPI sweep gives the same results as a local one: two ranks (A) against
# one process (B), one thread each: every run's delta and t_s in summary.json
# and its series.csv byte for byte.
set -u
bin="$1"; mpiexec="$2"; here="$(cd "$(dirname "$0")" && pwd)"
. "$here/common.sh"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
t0=$(date +%s.%N)
"$mpiexec" --allow-run-as-root --oversubscribe -np 2 "$bin" sweep "$here/tiny.ini" --out "$tmp/A" --threads 1 --quiet
rc=$?
expect "mpirun sweep exits 0 (got $rc)" test "$rc" -eq 0
"$bin" sweep "$here/tiny.ini" --out "$tmp/B" --threads 1 --quiet; rc=$?
expect "local sweep exits 0 (got $rc)" test "$rc" -eq 0
expect "A ran as 2 MPI ranks" grep -q '"ranks":[[:space:]]*2' "$tmp/A/sweep.json"
expect "A: 3 done" test "$(json_num "$tmp/A/sweep.json" done)" = 3
n=0
for d in "$tmp"/B/runs/*/; do
    r=$(basename "$d"); n=$((n + 1))
    for k in delta t_s v_i; do
        expect "$r: $k" test "$(json_num "$tmp/A/runs/$r/summary.json" $k)" = "$(json_num "$tmp/B/runs/$r/summary.json" $k)"
    done
    expect "$r: series.csv bytes" cmp -s "$tmp/A/runs/$r/series.csv" "$tmp/B/runs/$r/series.csv"
done
expect "3 runs compared" test "$n" -eq 3
echo "measured: $(awk -v a="$(date +%s.%N)" -v b="$t0" "BEGIN{printf \"%.1f\", a - b}") s"
finish
