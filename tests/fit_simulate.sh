#!/usr/bin/env bash
# `impactdem fit --simulate` on a tiny case (d = 6 mm, a bed of ~1000
# grains): the bed prepared and saved, the run, its own fit, the overlay in
# the figure; then the same with --bed reusing that bed.
set -u
bin="$1"; here="$(cd "$(dirname "$0")" && pwd)"
. "$here/sweep/common.sh"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
"$bin" model --d 0.006 --rho-ratio 1 --vi 0.5 --samples 100 |
    awk 'BEGIN { print "t,z" } $1 ~ /^[0-9.e-]+$/ && NF == 3 { print $1 "," $2 }' >"$tmp/data.csv"
fit=("$bin" fit "$tmp/data.csv" --d 0.006 --mass 0.001 --rho-ratio 1 --bootstrap 20 --threads 1 --simulate)
"${fit[@]}" --out "$tmp/A" >"$tmp/out" 2>"$tmp/err"; rc=$?
expect "fit --simulate exits 0 (got $rc: $(tail -3 "$tmp/err"))" test "$rc" -eq 0
expect "the bed saved in the folder" test -s "$tmp/A/bed.h5"
expect "the run's summary" test -s "$tmp/A/simulation/summary.json"
expect "the run's own law printed" grep -q "its own law, fitted as the data" "$tmp/out"
expect "fit.json has the simulation" grep -q '"simulation":' "$tmp/A/fit.json"
expect "fit.gp draws the run" grep -q "simulation/series.csv" "$tmp/A/fit.gp"
if command -v gnuplot >/dev/null; then expect "fit.png drawn" test -s "$tmp/A/fit.png"; fi
"${fit[@]}" --out "$tmp/B" --bed "$tmp/A/bed.h5" >"$tmp/out2" 2>"$tmp/err2"; rc=$?
expect "fit --simulate --bed exits 0 (got $rc: $(tail -3 "$tmp/err2"))" test "$rc" -eq 0
expect "the bed reused" grep -q "simulating on the bed $tmp/A/bed.h5" "$tmp/out2"
expect "no second bed" test ! -e "$tmp/B/bed.h5"
expect "the same run on the same bed" cmp -s "$tmp/A/simulation/series.csv" "$tmp/B/simulation/series.csv"
finish
