#!/usr/bin/env bash
# Part 4 of the friction report on the committed campaign (docs/friction:
# the plans, sweep records, summaries and force_points.json, not the
# series): the report made again from them, its law ratios recomputed from
# the printed laws, and eq. (4.2)'s stops from `impactdem model` at the
# printed laws and the mu = 0.3 runs' v_i/V. The records must be the
# friction scale's plans: a change of those plans (share/impactdem/plans/friction-*.ini) makes
# them another campaign's, refused, until the campaign is run again.
set -u
bin="$1"; src="$2"; here="$(cd "$(dirname "$0")" && pwd)"
. "$here/common.sh"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
(cd "$src" && find docs/friction \( -name plan.ini -o -name sweep.json -o -name bed_packing.csv \
    -o -path '*/runs/*/summary.json' -o -path '*/runs/*/force_points.json' \) -print0 |
    xargs -0 tar cf -) | (cd "$tmp" && tar xf -)
(cd "$tmp" && "$bin" reproduce --scale friction --out docs/friction --report-only --threads 1 --quiet) \
    >"$tmp/out" 2>&1; rc=$?
expect "report-only over the committed records exits 0 (got $rc: $(tail -2 "$tmp/out"))" test "$rc" -eq 0
rep="$tmp/docs/friction/REPORT.md"
expect "the report has part 4's answer" grep -qF "### What friction changes in the law" "$rep"
mu_max=$(sed -nE 's/^Each case.s law at μ = ([0-9.]+) over.*/\1/p' "$rep")
# a_z and a_v of every (case, beds, mu) row of the laws table, then each ratio row against them (the
# printed errors have two digits, so the recomputed ones agree to 10 %)
awk -F'|' -v top="$mu_max" '
    function v(s) { split(s, p, / ± /); return p[1] + 0 }
    function e(s) { split(s, p, / ± /); return p[2] + 0 }
    function trim(s) { gsub(/^ +| +$/, "", s); return s }
    /^### Each run.s own law/ { laws = 1 } /^### What friction changes/ { laws = 0; ratios = 1 }
    laws && NF == 9 && $4 ~ /[0-9]/ { k = trim($2) "/" trim($3) "/" trim($4) + 0
        az[k] = v($6); azs[k] = e($6); av[k] = v($7); avs[k] = e($7) }
    ratios && NF == 8 && $3 ~ /fric/ { c = trim($2); b = trim($3); z0 = c "/frictional/0"; t = c "/" b "/" top
        rz = az[t] / az[z0]; rv = av[t] / av[z0]
        sz = rz * sqrt((azs[t] / az[t]) ^ 2 + (azs[z0] / az[z0]) ^ 2); sv = rv * sqrt((avs[t] / av[t]) ^ 2 + (avs[z0] / av[z0]) ^ 2)
        d = (rv - rz) / sqrt(sz * sz + sv * sv); want = d >= 2 ? "F_v" : d <= -2 ? "F_z" : "neither (alike)"
        n++; if ((v($4) - rz) ^ 2 > (2e-3 * rz) ^ 2 || (v($5) - rv) ^ 2 > (2e-3 * rv) ^ 2 ||
                 (e($4) - sz) ^ 2 > (0.1 * sz) ^ 2 || (e($5) - sv) ^ 2 > (0.1 * sv) ^ 2 ||
                 ((trim($6) - d) < 0 ? d - trim($6) : trim($6) - d) > 0.1 * (d < 0 ? -d : d) + 0.05 || trim($7) != want) {
            print "ratio row " c " " b ": " $0 >"/dev/stderr"; wrong++ } }
    END { printf "%d %d\n", n, wrong }' "$rep" >"$tmp/ratios"
expect "six ratio rows (3 cases, 2 kinds of bed), each its laws' ratio ($(cat "$tmp/ratios"))" \
    test "$(cat "$tmp/ratios")" = "6 0"
# eq. (4.2) at the mu = 0.3 plateau runs' v_i/V, as `impactdem model` solves it
fig7="$tmp/docs/friction/exponents/mu0.3/fig7.csv"
us=$(awk -F, 'NR > 1 && $1 > 2 { print $1 }' "$fig7")
n_pl=$(sed -nE 's/^\| first stop\/τ_z plateau \(first v ≤ 0\) \| [^|]* \| [^|]*, n = ([0-9]+) \|.*/\1/p' "$rep")
expect "the plateau's runs are fig. 7's above v_i/V = 2 ($(echo $us | wc -w) against n = $n_pl)" \
    test "$(echo $us | wc -w)" = "$n_pl"
model_mean() { # a_z a_v: mean first stop over tau_z at the speeds $us
    for u in $us; do
        "$bin" model --d 1 --rho-ratio 1 --set integration.gravity=1 --vi "$u" --az "$1" --av "$2" --json | json_num /dev/stdin t_s
    done | awk '{ s += $1; n++ } END { printf "%.6g", s / n }'
}
for c in fig1 heavy light; do
    read -r a0 v0 a3 v3 < <(awk -F'|' -v c="$c" '
        function v(s) { split(s, p, / ± /); return p[1] + 0 }
        /^### Each run.s own law/ { laws = 1 } /^### What friction changes/ { laws = 0 }
        laws && $2 == " " c " " && $3 == " frictional " { m = $4 + 0; if (m == 0) { a0 = v($6); v0 = v($7) } if (m == 0.3) { a3 = v($6); v3 = v($7) } }
        END { print a0, v0, a3, v3 }' "$rep")
    t0=$(model_mean "$a0" "$v0"); t3=$(model_mean "$a3" "$v3")
    row=$(grep -F "| $c, its law |" "$rep")
    expect "$c: eq. (4.2)'s stops at its laws ($t0, $t3) in the report ($row)" \
        awk -F'|' -v t0="$t0" -v t3="$t3" -v row="$row" 'BEGIN { split(row, f, "|")
            ok = (f[3] - t0) ^ 2 < (1e-3 * t0) ^ 2 && (f[4] - t3) ^ 2 < (1e-3 * t3) ^ 2 && (f[5] - t3 / t0) ^ 2 < (2e-3 * t3 / t0) ^ 2
            exit !ok }'
done
# the measured ratio: the two first-stop plateaus of part 2, each with the larger of its errors
expect "the measured plateaus' ratio is part 2's" awk -F'|' '
    function se(s,   p) { n = split(s, p, /[ ±(),]+/); x = p[3]; if (s ~ /jackknife/ && p[6] > x) x = p[6]; return x }
    $2 ~ /^ first stop\/τ_z plateau/ { split($3, p, / ± /); split($4, r, / ± /); a = p[1] + 0; b = r[1] + 0; sa = se($3); sb = se($4) }
    $2 == " `exponents`, measured " { split($5, m, / ± /); q = b / a; sq = q * sqrt((sa / a) ^ 2 + (sb / b) ^ 2)
        found = 1; ok = (m[1] - q) ^ 2 < (2e-3 * q) ^ 2 && (m[2] - sq) ^ 2 < (0.1 * sq) ^ 2 }
    END { exit !(found && ok) }' "$rep"
finish
