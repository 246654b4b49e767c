#!/bin/sh
# Does the force law fitted to a single run's z(t) (impactdem fit) agree
# with the ensemble decomposition of impactdem analyze? (README.md here)
#
# Over the runs of a campaign folder (default: the paper campaign's main
# runs in docs/reproduction/paper/runs, d = 20-100 d_g as the analysis),
# each run's z(t) (series.csv, else the ~400 rows kept in force_points.json)
# is fitted twice: as a measured trajectory (t_0 and v_i fitted) and with the
# run's own contact (t_0 = 0, v_i as recorded). Beside: the analysis of the
# same runs (a_z, a_v, d_1/d at rho = rho_g from the forces at 1-2 d).
#
# usage: studies/fit_vs_analyze/run.sh [--runs DIR] [--work DIR] [--impactdem PATH]
# Writes DIR/results.csv (one row per run and variant) and DIR/summary.txt,
# and prints the summary. Needs no simulation: about a minute.
set -eu

STUDY=fit_vs_analyze
WORK=${TMPDIR:-/tmp}/impactdem-fit-vs-analyze
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
RUNS=$ROOT/docs/reproduction/paper/runs
. "$ROOT/studies/common.sh"

while [ $# -gt 0 ]; do
    case "$1" in
        --runs) [ $# -ge 2 ] || unknown_option "$1"; RUNS=$2 ;;
        *) study_option "$@" || unknown_option "$1" ;;
    esac
    shift 2
done
need_impactdem
mkdir -p "$WORK/csv"

# trajectory KEY FILE: the numbers of the array "KEY" of the object
# "trajectory" of a force_points.json, one a line (any JSON layout)
trajectory() {
    tr -d ' \t\r\n' <"$2" | sed -e 's/.*"trajectory":{\([^}]*\)}.*/\1/' -e "s/.*\"$1\":\[\([^]]*\)\].*/\1/" |
        tr ',' '\n'
}
# estimate KEY FILE: value, stderr and stderr_bootstrap of the top-level
# object "KEY" of a pretty-printed JSON file ("nan" for null)
estimate() {
    awk -v k="\"$1\":" '
        $1 == k && /^\t"/ { inside = 1; next }
        inside && $1 == "\"value\":" { v = $2 }
        inside && $1 == "\"stderr\":" { s = $2 }
        inside && $1 == "\"stderr_bootstrap\":" { b = $2 }
        inside && /^\t}/ { inside = 0 }
        END { gsub(/,/, "", v); gsub(/,/, "", s); gsub(/,/, "", b)
              if (v == "null") v = "nan"; if (s == "null") s = "nan"; if (b == "" || b == "null") b = "nan"
              print v, s, b }' "$2"
}

"$IMPACTDEM" analyze "$RUNS" --d-range 20:100 --json >"$WORK/analysis.json" 2>"$WORK/analysis.log"

echo "run,variant,d,rho_ratio,vi_over_V,v_i_run,v_i_fit,a_z,a_z_se,a_z_se_boot,a_v,a_v_se,a_v_se_boot,d1_over_d,rms_over_delta,points" \
    >"$WORK/results.csv"
: >"$WORK/failures.txt"
: >"$WORK/no_trajectory.txt"
for dir in "$RUNS"/*/; do
    s=$dir/summary.json
    [ -f "$s" ] || continue
    name=$(basename "$dir")
    d=$(value d "$s") R=$(value rho_ratio "$s") m=$(value projectile_mass "$s") vi=$(value v_i "$s")
    dg=$(value grain_diameter "$s") g=$(value gravity "$s") delta=$(value delta "$s")
    awk -v d="$d" -v dg="$dg" 'BEGIN { x = d / dg; exit !(x >= 20 * (1 - 1e-6) && x <= 100 * (1 + 1e-6)) }' || continue
    csv=$WORK/csv/$name.csv
    if [ -f "$dir/series.csv" ]; then
        cp "$dir/series.csv" "$csv"
    elif grep -q '"trajectory":' "$dir/force_points.json" 2>/dev/null; then
        trajectory t "$dir/force_points.json" >"$WORK/t.txt"
        trajectory z "$dir/force_points.json" >"$WORK/z.txt"
        { echo "t,z"; paste -d, "$WORK/t.txt" "$WORK/z.txt"; } >"$csv"
    else
        echo "$name" >>"$WORK/no_trajectory.txt"
        continue
    fi
    for variant in measured contact; do
        set -- --d "$d" --mass "$m" --rho-ratio "$R" --bootstrap 200 --json --set "integration.gravity=$g"
        [ "$variant" = contact ] && set -- "$@" --t0 0 --vi "$vi"
        if ! "$IMPACTDEM" fit "$csv" "$@" >"$WORK/fit.json" 2>"$WORK/fit.err"; then
            echo "$name $variant: $(cat "$WORK/fit.err")" >>"$WORK/failures.txt"
            continue
        fi
        set -- $(estimate a_z "$WORK/fit.json") $(estimate a_v "$WORK/fit.json") \
            $(estimate d_1 "$WORK/fit.json") $(estimate v_i "$WORK/fit.json")
        rms=$(value rms "$WORK/fit.json") points=$(value points "$WORK/fit.json")
        awk -v OFS=, -v n="$name" -v var="$variant" -v d="$d" -v R="$R" -v g="$g" -v vi="$vi" -v delta="$delta" \
            -v az="$1" -v azs="$2" -v azb="$3" -v av="$4" -v avs="$5" -v avb="$6" -v d1="$7" -v vf="${10}" \
            -v rms="$rms" -v p="$points" \
            'BEGIN { print n, var, d, R, vi / sqrt(R * g * d), vi, vf, az, azs, azb, av, avs, avb, d1 / d, rms / delta, p }' \
            >>"$WORK/results.csv"
    done
done

# the summary: the analysis beside the fits' mean (its standard error from
# the spread over runs) and median, for each variant
set -- $(estimate a_z "$WORK/analysis.json") $(estimate a_v "$WORK/analysis.json") \
    $(estimate d1_over_d "$WORK/analysis.json")
awk -F, -v az="$1" -v azs="$2" -v av="$4" -v avs="$5" -v d1="$7" -v d1s="$8" -v runs="$RUNS" '
    function stats(key, arr, n,    i, j, t, m, s) {
        for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++) if (arr[j] < arr[i]) { t = arr[i]; arr[i] = arr[j]; arr[j] = t }
        m = 0; for (i = 1; i <= n; i++) m += arr[i] / n
        s = 0; for (i = 1; i <= n; i++) s += (arr[i] - m) ^ 2 / (n - 1)
        mean[key] = m; sem[key] = sqrt(s / n); sd[key] = sqrt(s)
        med[key] = n % 2 ? arr[(n + 1) / 2] : 0.5 * (arr[n / 2] + arr[n / 2 + 1])
    }
    NR > 1 && $8 != "nan" {
        v = $2; k = ++count[v]; AZ[v, k] = $8; AV[v, k] = $11; RMS[v, k] = $15; VR[v, k] = $7 / $6
        if ($4 == 1) { kk = ++count1[v]; D1[v, kk] = $14 }
        if ($5 > 3) { kh = ++counth[v]; AZH[v, kh] = $8; AVH[v, kh] = $11 }
        bn = sprintf("%.1f", $5); if (!(bn in seen)) { seen[bn] = 1; bins[++nb] = bn }
        kb = ++countb[v, bn]; BZ[v, bn, kb] = $8; BV[v, bn, kb] = $11; BR[v, bn, kb] = $15; BW[v, bn, kb] = $7 / $6
    }
    function report(label, key, ref, refse) {
        printf "  %-34s mean %.3f ± %.3f (sd %.3f), median %.3f;  analyze %.3f ± %.3f:  %+.2f combined errors\n",
               label, mean[key], sem[key], sd[key], med[key], ref, refse, (mean[key] - ref) / sqrt(sem[key]^2 + refse^2)
    }
    END {
        printf "runs: %s (d = 20-100 d_g)\n", runs
        printf "analyze (forces at 1-2 d): a_z = %.3f ± %.3f, a_v = %.3f ± %.3f, d_1/d (rho = rho_g) = %.3f ± %.3f\n",
               az, azs, av, avs, d1, d1s
        for (vi = 1; vi <= 2; vi++) {
            v = vi == 1 ? "measured" : "contact"
            n = count[v]; if (n < 2) continue
            for (i = 1; i <= n; i++) { a[i] = AZ[v, i]; b[i] = AV[v, i]; c[i] = RMS[v, i]; r[i] = VR[v, i] }
            stats("az", a, n); stats("av", b, n); stats("rms", c, n); stats("vr", r, n)
            printf "fit, %s (%d runs; residual rms a median %.2g of delta", v == "measured" ? "t_0 and v_i fitted" : "t_0 = 0, v_i of the run", n, med["rms"]
            if (v == "measured") printf "; fitted v_i a median %.3f of the run'"'"'s", med["vr"]
            printf "):\n"
            report("a_z", "az", az, azs); report("a_v", "av", av, avs)
            n1 = count1[v]
            if (n1 >= 2) { for (i = 1; i <= n1; i++) e[i] = D1[v, i]; stats("d1", e, n1)
                           report(sprintf("d_1/d at rho = rho_g (%d runs)", n1), "d1", d1, d1s) }
            nh = counth[v]
            if (nh >= 2) { for (i = 1; i <= nh; i++) { a[i] = AZH[v, i]; b[i] = AVH[v, i] }
                           stats("azh", a, nh); stats("avh", b, nh)
                           report(sprintf("a_z, v_i/V > 3 (%d runs)", nh), "azh", az, azs)
                           report(sprintf("a_v, v_i/V > 3 (%d runs)", nh), "avh", av, avs) }
            printf "  by v_i/V:   runs   a_z (median, sd)   a_v (median, sd)   rms/delta   v_i fit/run\n"
            for (i = 1; i <= nb; i++) for (j = i + 1; j <= nb; j++) if (bins[j] + 0 < bins[i] + 0) { t = bins[i]; bins[i] = bins[j]; bins[j] = t }
            for (i = 1; i <= nb; i++) {
                bb = bins[i]; m = countb[v, bb]; if (m < 2) continue
                for (j = 1; j <= m; j++) { a[j] = BZ[v, bb, j]; b2[j] = BV[v, bb, j]; c[j] = BR[v, bb, j]; r[j] = BW[v, bb, j] }
                stats("bz", a, m); stats("bv", b2, m); stats("br", c, m); stats("bw", r, m)
                printf "  %8s   %4d   %.3f  %.3f      %.3f  %.3f      %.4f      %.3f\n", bb, m, med["bz"], sd["bz"], med["bv"], sd["bv"], med["br"], med["bw"]
            }
        }
    }' "$WORK/results.csv" >"$WORK/summary.txt"
skipped=$(wc -l <"$WORK/no_trajectory.txt")
[ "$skipped" -eq 0 ] || echo "runs without a z(t) (neither series.csv nor a trajectory in force_points.json): $skipped" \
    >>"$WORK/summary.txt"
failures=$(wc -l <"$WORK/failures.txt")
[ "$failures" -eq 0 ] || echo "fits that failed ($failures): $WORK/failures.txt" >>"$WORK/summary.txt"
cat "$WORK/summary.txt"
