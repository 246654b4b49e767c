#!/bin/sh
# Where does kappa come from? (README.md here; docs/analysis.md, "kappa")
#
# At fixed rho/rho_g and H/d a larger projectile hits faster (v ~ d^1/2) and
# loads the bed harder (stresses ~ d), so delta/d could grow with d through
# (i) softness: overlap/d_g ~ (d/k)^(2/3), a function of d/k only; or
# (ii) restitution: 1 - e_n ~ gamma k^(-2/5) v^(-1/5), a function of
#      gamma v^(-1/5) only; or
# (iii) the grain scale itself, d/d_g (discreteness).
# The same impact (d = 20 mm, rho = rho_g, v_i/V = 2, the paper campaign's
# bed w160_h77_s1) is run with k x 0.1 and x 10 (gamma scaled by the factor
# ^0.4 so that e_n(v) is unchanged; dt scaled with the contact time), with
# gamma x 0.5 and x 2, and with v_i changed by +-1e-4 (the wider noise
# ensemble is ../timestep's). Each reading predicts delta/d for each run
# (columns of results.csv). Last, the grain scale directly: d = 40 mm into
# 2 mm grains (grains2mm.csv).
#
# usage: studies/kappa_origin/run.sh [--bed BED.h5] [--work DIR] [--threads T]
#            [--impactdem PATH] [--kappa K]
# Without --bed the bed is prepared as the campaign did (160 mm, 12,848
# grains, seed 1). Resumable: finished runs are kept. Writes
# DIR/results.csv and DIR/grains2mm.csv and prints them.
set -eu

STUDY=kappa_origin
WORK=${TMPDIR:-/tmp}/impactdem-kappa-origin
KAPPA=0.160   # the paper campaign's fit on 59 runs (docs/reproduction/paper/REPORT.md)
. "$(cd "$(dirname "$0")/.." && pwd)/common.sh"

while [ $# -gt 0 ]; do
    case "$1" in
        --kappa) [ $# -ge 2 ] || unknown_option "$1"; KAPPA=$2 ;;
        *) study_option "$@" || unknown_option "$1" ;;
    esac
    shift 2
done
study_setup

D=0.02
VI=0.8854            # v_i/V = 2 at d = 20 mm, rho = rho_g: V = sqrt(g d) = 0.4427 m/s
E0=69e9              # the paper's E*
G0=0.065             # the paper's gamma

run() { # run NAME K_FACTOR GAMMA_FACTOR DT VI
    dir=$WORK/$1
    [ -f "$dir/summary.json" ] && return 0
    echo "$STUDY: run $1" >&2
    E=$(awk -v e="$E0" -v f="$2" 'BEGIN { printf "%.6g", e * f }')
    G=$(awk -v g="$G0" -v f="$3" 'BEGIN { printf "%.6g", g * f }')
    # --bed-differs: the contact law changed on the campaign's packing, on purpose (recorded in the summary)
    "$IMPACTDEM" impact --bed "$BED" --d $D --rho-ratio 1 --vi "$5" --out "$dir" --no-png --quiet --bed-differs \
        --threads "$THREADS" --set material.effective_modulus="$E" --set contact.gamma="$G" \
        --set integration.dt="$4"
}

# name, k factor, gamma factor, dt (contact time ~ k^-0.4: 1e-7 s / 10^0.4 = 4e-8 s for k x 10), v_i
RUNS="base 1 1 1e-7 $VI
soft 0.1 0.398107 1e-7 $VI
stiff 10 2.51189 4e-8 $VI
damped_less 1 0.5 1e-7 $VI
damped_more 1 2 1e-7 $VI
vi_plus 1 1 1e-7 0.885489
vi_minus 1 1 1e-7 0.885311"

echo "$RUNS" | while read -r name kf gf dt vi; do run "$name" "$kf" "$gf" "$dt" "$vi"; done

# Predictions of delta/d, each reading from the base run's delta/d:
# softness: delta/d ~ k^-kappa; restitution: delta/d ~ (gamma k^-0.4)^(-10 kappa);
# grain scale: unchanged.
out=$WORK/results.csv
base=$(value delta "$WORK/base/summary.json")
{
    echo "run,k_factor,gamma_factor,dt,v_i,delta_over_d,t_s,ratio_to_base,softness_predicts,restitution_predicts,grain_scale_predicts"
    echo "$RUNS" | while read -r name kf gf dt vi; do
        s=$WORK/$name/summary.json
        awk -v n="$name" -v kf="$kf" -v gf="$gf" -v dt="$dt" -v vi="$vi" -v d="$D" -v kap="$KAPPA" \
            -v del="$(value delta "$s")" -v ts="$(value t_s "$s")" -v b="$base" 'BEGIN {
            b_d = b / d
            restitution = gf * kf ^ -0.4
            printf "%s,%s,%s,%s,%s,%.4f,%.5f,%.4f,%.3f,%.3f,%.3f\n", n, kf, gf, dt, vi, del / d, ts, del / b,
                b_d * kf ^ -kap, b_d * restitution ^ (-10 * kap), b_d
        }'
    done
} > "$out.tmp"
mv "$out.tmp" "$out"
cat "$out"

# The grain scale directly: d = 40 mm into grains of 2 mm, every grain-scale
# quantity scaled with the grain (k follows from E* at d_g; gamma x 4 keeps
# e_n(v); dt and the protocol's times and speeds x sqrt 2, kinetic energies
# x 16). If delta/d depends on d/d_g it equals the d = 20 mm ensemble of
# ../timestep (1.107); if on d alone, the campaign's d = 40 mm run (1.269).
G2="--set material.grain_diameter=0.002 --set contact.gamma=0.26 --set integration.dt=2e-7
    --set bed.rest_kinetic=1.6e-12 --set bed.rest_speed=0.00707 --set impact.stop_speed=0.00707
    --set impact.stop_hold=0.02828 --set impact.series_interval=1.414e-5"
bed2=$WORK/bed-w320_grains2mm_s1.h5
if [ ! -f "$bed2" ]; then
    echo "$STUDY: preparing the bed of 2 mm grains (12,848 grains; about 5 min on one core)" >&2
    # shellcheck disable=SC2086 # G2 is a list of options
    "$IMPACTDEM" prepare --out "$bed2" --width 0.32 --grains 12848 --seed 1 --threads "$THREADS" --quiet $G2 >&2
fi
out2=$WORK/grains2mm.csv
echo "run,d,d_g,v_i,delta_over_d" > "$out2.tmp"
for vi in 1.2522 1.253452; do   # v_i/V = 2 at d = 40 mm, and v_i x 1.001 (noise)
    dir=$WORK/grains2mm_vi$vi
    if [ ! -f "$dir/summary.json" ]; then
        echo "$STUDY: run grains2mm_vi$vi" >&2
        # shellcheck disable=SC2086
        "$IMPACTDEM" impact --bed "$bed2" --d 0.04 --rho-ratio 1 --vi "$vi" --out "$dir" --no-png --quiet \
            --threads "$THREADS" $G2
    fi
    awk -v n="grains2mm_vi$vi" -v vi="$vi" -v del="$(value delta "$dir/summary.json")" \
        'BEGIN { printf "%s,0.04,0.002,%s,%.4f\n", n, vi, del / 0.04 }' >> "$out2.tmp"
done
mv "$out2.tmp" "$out2"
cat "$out2"

