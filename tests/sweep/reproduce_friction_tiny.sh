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
# the report: each part, its numbers from the runs (delta/d as in delta_mu.csv), the undetermined as –, as in the paper REPORT
rep="$R/REPORT.md"
for s in "| mu | 4 | 4 | 0 | 0 |" "| mu_flat | 2 | 2 | 0 | 0 |" "| exponents | 8 | 8 | 0 | 0 |" \
         "## The frictional beds" "## 1. δ/d and t_s against μ" "### δ(μ): δ ∝ 1/μ or a weak correction?" \
         "## 2. Eq. (2.1) at μ = 0.3 beside μ = 0" "## 3. The rise at the end against μ" \
         "## 4. Where frictional dissipation enters" "## What this scale gives up" \
         "| tiny | frictional | 0 | 2 (0) |" "| tiny | frictional | 0.3 | 2 (0) |" "| tiny | frictionless | 0.3 | 2 (0) |" \
         "| tiny | frictional | – (the power law needs runs at two coefficients above 0"; do
    expect "REPORT.md has '$s'" grep -qF -- "$s" "$rep"
done
commit=$("$bin" --version | sed -E 's/.*source commit ([^)]*)\).*/\1/')
expect "REPORT.md names the commit that made the 14 runs ($commit)" \
    grep -qF "Code: the 14 finished runs were finished by source commit \`$commit\` (14)" "$rep"
dd=$(awk -F, '$1 == "tiny" && $2 == "frictionless" { printf "%.4g", $5 }' "$R/delta_mu.csv")
expect "delta/d of the frictionless beds ($dd) in the report" grep -qF "| tiny | frictionless | 0.3 | 2 (0) | $dd ±" "$rep"
expect "delta_mu.csv: 3 points" test "$(grep -c '^tiny,' "$R/delta_mu.csv")" = 3
if command -v gnuplot >/dev/null; then expect "delta_mu.png drawn" test -s "$R/delta_mu.png"; fi
# friction's effect split per bed seed: the contacts' alone (frictionless bed), the packing's, the whole
ratios=$(for s in 1 2; do
    d0=$(json_num "$R/mu/runs/d4_rho1_v0.5_x0.5_s${s}_mu0/summary.json" delta)
    df=$(json_num "$R/mu/runs/d4_rho1_v0.5_x0.5_s${s}_mu0.3/summary.json" delta)
    dc=$(json_num "$R/mu_flat/runs/d4_rho1_v0.5_x0.5_s${s}_mu0.3/summary.json" delta)
    echo "$d0 $dc $df"
done | awk '{ c += $2 / $1; p += $3 / $2; w += $3 / $1 } END { printf "%.4g ± [^|]* \\| %.4g ± [^|]* \\| %.4g ±", c / 2, p / 2, w / 2 }')
expect "REPORT.md splits friction's effect per seed ($ratios)" grep -qE "^\| tiny \| 0.3 \| 2 \| $ratios" "$rep"
# part 4's own laws: each run's force_points.json written from its series; the report's a_z and a_v
# the mean of `impactdem fit` on those trajectories (the same options a user gives it)
expect "REPORT.md has the runs' own laws" grep -qF "### Each run's own law against μ" "$rep"
for r in "$R"/mu/runs/* "$R"/mu_flat/runs/*; do expect "$(basename "$r")/force_points.json written" test -s "$r/force_points.json"; done
fp_csv() { # the trajectory of a force_points.json as a t,z CSV, the numbers as written
    awk '/"t":[[:space:]]*\[/ { t = $0 } /"z":[[:space:]]*\[/ { z = $0 }
         END { gsub(/.*\[|\].*|[[:space:]]/, "", t); gsub(/.*\[|\].*|[[:space:]]/, "", z)
               n = split(t, T, ","); split(z, Z, ","); print "t,z"; for (i = 1; i <= n; i++) printf "%s,%s\n", T[i], Z[i] }' "$1"
}
fits=""
for s in 1 2; do
    r="$R/mu/runs/d4_rho1_v0.5_x0.5_s${s}_mu0"
    fp_csv "$r/force_points.json" >"$tmp/law$s.csv"
    "$bin" fit "$tmp/law$s.csv" --d 0.004 --mass "$(json_num "$r/summary.json" projectile_mass)" --rho-ratio 1 \
        --bootstrap 0 --json >"$tmp/law$s.json" 2>/dev/null
    fits="$fits $(grep -A1 '"a_z":' "$tmp/law$s.json" | json_num /dev/stdin value) $(grep -A1 '"a_v":' "$tmp/law$s.json" | json_num /dev/stdin value)"
done
law=$(echo "$fits" | awk '{ printf "%.4g ± [^|]* \\| %.4g ±", ($1 + $3) / 2, ($2 + $4) / 2 }')
expect "the mu = 0 runs' own laws (a_z, a_v: $law) as impactdem fit finds them" grep -qE "^\| tiny \| frictional \| 0 \| 2 \(2\) \| $law" "$rep"
# part 1's first stop beside t_s: these runs are cut at 20 ms before v reaches 0 (summary.json: null), so
# neither a number nor a 0 stands for it
expect "the cut runs have no first stop in summary.json" \
    test "$(json_num "$R/mu/runs/d4_rho1_v0.5_x0.5_s1_mu0/summary.json" t_first_stop)" = null
expect "part 1's first stop of the cut runs is a dash" \
    grep -qE "^\| tiny \| frictional \| 0 \| 2 \(0\) \| [^|]+ \| [^|]+ \| – \| [^|]+ \|$" "$rep"
expect "delta_mu.csv: first stop columns 17-18, undetermined" \
    test "$(awk -F, '$1 == "tiny" && $3 == 0 { print NF, $17 }' "$R/delta_mu.csv")" = "18 nan"
expect "part 2's first-stop plateau beside t_s's, undetermined for the cut runs" \
    grep -qE "^\| first stop/τ_z plateau \(first v ≤ 0\) \| – \(needs >= 2 runs with v_i/V > 2 and a first stop; found 0\) \| – " "$rep"
# part 2's change column, recomputed from the printed halves: μ = 0.3's α less μ = 0's, over the two errors
# (each the larger of the fit's and the jackknife's) in quadrature, and the sentence's direction against 1/3
expect "part 2: the change of alpha is its halves' difference, in their errors" \
    awk -F'|' '$2 ~ /^ α \(δ\/d against H\/d\) $/ {
        n = split($3, p, /[ ±(),]+/); split($4, r, /[ ±(),]+/); split($5, c, /[ ()]+/)
        sp = p[3]; if ($3 ~ /jackknife/ && p[6] > sp) sp = p[6]
        sr = r[3]; if ($4 ~ /jackknife/ && r[6] > sr) sr = r[6]
        d = r[2] - p[2]; z = d / sqrt(sp * sp + sr * sr)
        ok = (c[2] - d) ^ 2 <= (5e-4 * (p[2] + r[2]) + 5e-3 * (d < 0 ? -d : d)) ^ 2 && (c[3] - z) ^ 2 <= (0.1 * z) ^ 2
        found = 1 } END { exit !(found && ok) }' "$rep"
dir=$(awk -F'|' '$2 ~ /^ α \(δ\/d against H\/d\) $/ { split($3, p, /[ ±]+/); split($4, r, /[ ±]+/)
    a = p[2] - 1 / 3; b = r[2] - 1 / 3; print (b * b < a * a ? "toward" : "away from") }' "$rep")
expect "part 2: the sentence moves alpha $dir 1/3, as its halves do" grep -qE "^Against the experiments: α moves from [^,]+, $dir 1/3 " "$rep"
expect "part 2: an undetermined row has no change" grep -qE "^\| β \(against ρ/ρ_g\) \| – .* \| – \|$" "$rep"
sed -n "/### Each run's own law/,\$p" "$rep" >"$tmp/laws"
rm -f "$R"/mu/runs/*/series.csv "$R"/mu/runs/*/series.h5
"$bin" reproduce --scale friction-tiny --out "$R" --report-only --quiet >/dev/null 2>&1
sed -n "/### Each run's own law/,\$p" "$rep" >"$tmp/laws2"
expect "without the series, the same laws from force_points.json" cmp -s "$tmp/laws" "$tmp/laws2"
fp="$R/mu_flat/runs/d4_rho1_v0.5_x0.5_s1_mu0.3/force_points.json"
echo '{"damaged": ' >"$fp"
"$bin" reproduce --scale friction-tiny --out "$R" --report-only --quiet >/dev/null 2>&1
expect "a damaged force_points.json is left as it is" test "$(cat "$fp")" = '{"damaged": '
expect "... and its run's law is not made up" grep -qF "| tiny | frictionless | 0.3 | 2 (1) |" "$rep"
cp "$R/mu/sweep.json" "$tmp/mu.sweep.json"; cp "$R/exponents/sweep.json" "$tmp/exponents.sweep.json"
"$bin" reproduce --scale friction-tiny --out "$R" --quiet >/dev/null 2>&1; rc=$?
expect "second reproduce exits 0" test "$rc" -eq 0
expect "second reproduce runs nothing: the sweeps' records as they were" \
    bash -c "cmp -s '$tmp/mu.sweep.json' '$R/mu/sweep.json' && cmp -s '$tmp/exponents.sweep.json' '$R/exponents/sweep.json'"
"$bin" reproduce --scale friction-tiny --out "$R" --report-only --quiet >/dev/null 2>&1; rc=$?
expect "report-only exits 0" test "$rc" -eq 0
expect "report-only marks the report partial" grep -q '^\*\*Partial\*\*' "$rep"
# the beds are not committed: a checkout without them keeps the packing table, from mu/bed_packing.csv
b=$(ls "$R"/mu/beds/bed-*_s1_mu0.3.h5)
tag=$(basename "$b" .h5); tag=${tag#bed-}
phi=$("$bin" inspect "$b" --json | json_num /dev/stdin packing_fraction)
z=$("$bin" inspect "$b" --json | grep -m1 '"coordination":' | json_num /dev/stdin coordination)
expect "bed_packing.csv: a row per bed" test "$(tail -n +2 "$R/mu/bed_packing.csv" | wc -l)" = 4
expect "bed_packing.csv: $tag's φ and z as inspect measures them ($phi, $z)" \
    awk -F, -v t="$tag" -v p="$phi" -v z="$z" '$1 == t { found = 1; ok = ($4 - p) ^ 2 < 1e-24 && ($5 - z) ^ 2 < 1e-20 } END { exit !(found && ok) }' "$R/mu/bed_packing.csv"
echo "w1_h1_s9_mu9,9,1,0.5,3" >>"$R/mu/bed_packing.csv"
"$bin" reproduce --scale friction-tiny --out "$R" --report-only --quiet >/dev/null 2>&1
expect "bed_packing.csv keeps the row of a bed the plan does not have" grep -qx "w1_h1_s9_mu9,9,1,0.5,3" "$R/mu/bed_packing.csv"
expect "... beside the plan's beds, measured again" test "$(tail -n +2 "$R/mu/bed_packing.csv" | wc -l)" = 5
sed -n '/^## The frictional beds/,/^## 1\./p' "$rep" >"$tmp/beds1"
mv "$R/mu/beds" "$tmp/beds_away"
"$bin" reproduce --scale friction-tiny --out "$R" --report-only --quiet >/dev/null 2>&1
sed -n '/^## The frictional beds/,/^## 1\./p' "$rep" >"$tmp/beds2"
expect "without the beds, the same packing table" cmp -s "$tmp/beds1" "$tmp/beds2"
expect "... and not an empty one" grep -qF "| $tag | 0.3 |" "$tmp/beds2"
mv "$tmp/beds_away" "$R/mu/beds"
"$bin" reproduce --scale tiny --out "$R/mu" --dry-run >/dev/null 2>"$tmp/e2"; rc=$?
expect "a folder of another campaign is refused (got $rc)" test "$rc" -eq 2
expect "... saying so" grep -q "is not the plan of --scale tiny" "$tmp/e2"
finish
