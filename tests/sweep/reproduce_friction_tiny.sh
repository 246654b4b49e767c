#!/usr/bin/env bash
# `impactdem reproduce --scale friction-tiny` end to end: the three plans,
# their sweeps (frictional beds one per mu, frictionless beds shared), the
# report and its figure; a second invocation runs nothing; a folder holding
# another campaign is refused.
set -u
bin="$1"; here="$(cd "$(dirname "$0")" && pwd)"
. "$here/common.sh"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
R="$tmp/R"
"$bin" reproduce --scale friction-tiny --out "$R" --quiet >"$tmp/out" 2>"$tmp/err"; rc=$?
expect "reproduce exits 0 (got $rc: $(tail -3 "$tmp/err"))" test "$rc" -eq 0
for f in mu/plan.ini mu_flat/plan.ini exponents/plan.ini mu/sweep.json mu_flat/sweep.json exponents/sweep.json \
         REPORT.md delta_mu.csv delta_mu.gp exponents/mu0/analysis.json exponents/mu0.3/analysis.json; do
    expect "$f written" test -s "$R/$f"
done
expect "4 + 2 + 8 runs done" test "$(json_num "$R/mu/sweep.json" done) $(json_num "$R/mu_flat/sweep.json" done) $(json_num "$R/exponents/sweep.json" done)" = "4 2 8"
# the beds: one per seed and mu on frictional beds, one per seed shared by the coefficients on frictionless ones
expect "frictional beds, one per seed and mu" test "$(ls "$R"/mu/beds/*.h5 | wc -l)" = 4
expect "a frictional bed is tagged with its mu" test -s "$(ls "$R"/mu/beds/bed-*_s2_mu0.3.h5)"
expect "frictionless beds, one per seed" test "$(ls "$R"/mu_flat/beds/*.h5 | wc -l)" = 2
expect "the frictional bed holds its contacts' history" \
    bash -c "'$bin' inspect \$(ls '$R'/mu/beds/bed-*_s1_mu0.3.h5) | grep -q 'friction .*contacts hold a history'"
expect "the frictionless bed of mu_flat holds none" \
    bash -c "! '$bin' inspect \$(ls '$R'/mu_flat/beds/bed-*_s1.h5) | grep -q 'friction '"
expect "a run on it has friction" grep -q '"friction.mu":[[:space:]]*"0.29' "$R"/mu_flat/runs/d4_rho1_v0.5_x0.5_s1_mu0.3/summary.json
# the report: each part, its numbers from the runs (delta/d as in delta_mu.csv), the undetermined as null
rep="$R/REPORT.md"
for s in "| mu | 4 | 4 | 0 | 0 |" "| mu_flat | 2 | 2 | 0 | 0 |" "| exponents | 8 | 8 | 0 | 0 |" \
         "## The frictional beds" "## 1. δ/d and t_s against μ" "### δ(μ): δ ∝ 1/μ or a weak correction?" \
         "## 2. Eq. (2.1) at μ = 0.3 beside μ = 0" "## 3. The rise at the end against μ" \
         "## 4. Where frictional dissipation enters" "## What this scale gives up" \
         "| tiny | frictional | 0 | 2 (0) |" "| tiny | frictional | 0.3 | 2 (0) |" "| tiny | frictionless | 0.3 | 2 (0) |" \
         "| tiny | frictional | null (the power law needs runs at two coefficients above 0"; do
    expect "REPORT.md has '$s'" grep -qF -- "$s" "$rep"
done
dd=$(awk -F, '$1 == "tiny" && $2 == "frictionless" { printf "%.4g", $5 }' "$R/delta_mu.csv")
expect "delta/d of the frictionless beds ($dd) in the report" grep -qF "| tiny | frictionless | 0.3 | 2 (0) | $dd ±" "$rep"
expect "delta_mu.csv: 3 points" test "$(grep -c '^tiny,' "$R/delta_mu.csv")" = 3
if command -v gnuplot >/dev/null; then expect "delta_mu.png drawn" test -s "$R/delta_mu.png"; fi
"$bin" reproduce --scale friction-tiny --out "$R" --quiet >/dev/null 2>&1; rc=$?
expect "second reproduce exits 0" test "$rc" -eq 0
expect "second reproduce runs nothing" test "$(json_num "$R/mu/sweep.json" ran)$(json_num "$R/exponents/sweep.json" ran)" = "00"
"$bin" reproduce --scale friction-tiny --out "$R" --report-only --quiet >/dev/null 2>&1; rc=$?
expect "report-only exits 0" test "$rc" -eq 0
expect "report-only marks the report partial" grep -q '^\*\*Partial\*\*' "$rep"
"$bin" reproduce --scale tiny --out "$R/mu" --dry-run >/dev/null 2>"$tmp/e2"; rc=$?
expect "a folder of another campaign is refused (got $rc)" test "$rc" -eq 2
expect "... saying so" grep -q "is not the plan of --scale tiny" "$tmp/e2"
finish
