#!/bin/sh
# Is the paper's time step converged for the impacts? (README.md here)
#
# The same impacts (d = 20 mm, rho = rho_g, v_i/V = 2 and 6, on the paper
# campaign's bed w160_h77_s1) at dt = 0.2, 0.1 (the paper's) and 0.05 us,
# and at dt = 0.1 us with v_i changed by 1e-4 to 1e-3, which measures the
# noise of one packing (delta itself moves by < 5e-4 there, the rest is the
# chaos of the grains). dt = 0.4 us is refused by impactdem (more than a
# fifth of the contact time at 10 m/s).
#
# usage: studies/timestep/run.sh [--bed BED.h5] [--work DIR] [--threads T] [--impactdem PATH]
# Resumable: finished runs are kept. Writes DIR/results.csv and prints it.
set -eu

STUDY=timestep
WORK=${TMPDIR:-/tmp}/impactdem-timestep
. "$(cd "$(dirname "$0")/.." && pwd)/common.sh"

while [ $# -gt 0 ]; do
    study_option "$@" || unknown_option "$1"
    shift 2
done
study_setup

# name, v_i/V, dt, v_i (V = sqrt(g d) = 0.4427 m/s at d = 20 mm, rho = rho_g).
# The v_i runs at dt = 0.1 us are the noise of one packing: v_i x (1 +- 1e-4,
# 3e-4, 1e-3) moves delta deterministically by at most ~5e-4 (delta ~ H^alpha).
RUNS="v2_dt0.1 2 1e-7 0.8854
v2_dt0.2 2 2e-7 0.8854
v2_dt0.05 2 5e-8 0.8854
v2_vi_plus 2 1e-7 0.885489
v2_vi_minus 2 1e-7 0.885311
v6_dt0.1 6 1e-7 2.656
v2_vi_plus3 2 1e-7 0.885666
v2_vi_minus3 2 1e-7 0.885134
v2_vi_plus10 2 1e-7 0.886285
v2_vi_minus10 2 1e-7 0.884515
v6_dt0.2 6 2e-7 2.656
v6_dt0.05 6 5e-8 2.656
v6_vi_plus 6 1e-7 2.656266
v6_vi_minus 6 1e-7 2.655734
v6_vi_plus3 6 1e-7 2.656797
v6_vi_minus3 6 1e-7 2.655203"

echo "$RUNS" | while read -r name vv dt vi; do
    dir=$WORK/$name
    [ -f "$dir/summary.json" ] && continue
    echo "$STUDY: run $name" >&2
    "$IMPACTDEM" impact --bed "$BED" --d 0.02 --rho-ratio 1 --vi "$vi" --out "$dir" --no-png --quiet \
        --threads "$THREADS" --set integration.dt="$dt"
done

out=$WORK/results.csv
{
    echo "run,vi_over_V,dt,v_i,delta_over_d,ratio_to_dt0.1,t_s,t_s_ratio_to_dt0.1,steps"
    echo "$RUNS" | while read -r name vv dt vi; do
        s=$WORK/$name/summary.json
        b=$WORK/v${vv}_dt0.1/summary.json
        awk -v n="$name" -v vv="$vv" -v dt="$dt" -v vi="$vi" -v del="$(value delta "$s")" -v ts="$(value t_s "$s")" \
            -v st="$(value steps "$s")" -v bd="$(value delta "$b")" -v bt="$(value t_s "$b")" 'BEGIN {
            printf "%s,%s,%s,%s,%.4f,%.4f,%.5f,%.4f,%s\n", n, vv, dt, vi, del / 0.02, del / bd, ts, ts / bt, st
        }'
    done
} > "$out.tmp"
mv "$out.tmp" "$out"
cat "$out"

# Per v_i/V: the runs at dt = 0.1 us (mean and sd of delta/d: the noise of
# one packing), and each other dt's delta/d in units of that sd.
awk -F, 'NR > 1 { if ($3 == "1e-7") { n[$2]++; s[$2] += $5; ss[$2] += $5 * $5 } else other[$2] = other[$2] " " $3 ":" $5 }
END {
    for (v in n) {
        m = s[v] / n[v]; sd = n[v] > 1 ? sqrt((ss[v] - n[v] * m * m) / (n[v] - 1)) : 0
        printf "v_i/V = %s: dt = 1e-7 s, %d runs: delta/d = %.4f, sd %.4f (%.2f %%);", v, n[v], m, sd, 100 * sd / m
        k = split(other[v], o, " ")
        for (i = 1; i <= k; i++) {
            split(o[i], p, ":")
            z = sd > 0 ? (p[2] - m) / sd : 0
            printf " dt = %s s: %.4f (%+.1f sd)", p[1], p[2], z
        }
        printf "\n"
    }
}' "$out"
