#!/bin/sh
# The floor's and the walls' part of kappa at large d (README.md here;
# issue 32, point 8).
#
# The paper grid's d = 70 mm, rho = rho_g, v_i/V = 6 impact stops 1.19 d
# above the floor of its bed (560 x 269 mm, 157,100 grains), against
# 1.69 d at d = 20 mm. The same impact is run again on a bed twice as deep
# (deep.ini: 560 x 538 mm) and on one twice as wide (wide.ini: 1120 x 269
# mm), 314,200 grains each, prepared by the same protocol from the same
# seed. If the floor or the walls stiffen the bed under the projectile,
# delta is larger on the bigger bed; the difference, over ln(70/20), bounds
# their part of kappa (delta/d ~ (d/d_g)^kappa between d = 20 and 70 mm).
#
# usage: studies/floor_walls/run.sh [--work DIR] [--threads T] [--impactdem PATH]
#            [--grid RUN_DIR] [--compare-only]
# DIR (default docs/reproduction/paper/floor, where the campaign ran them)
# gets deep/ and wide/, each a resumable sweep (~10 h of one core each,
# the bed included). RUN_DIR: the grid's run (default
# docs/reproduction/paper/runs/d70_rho1_v4.97_x0.5_s1). Writes
# DIR/results.csv and prints it; --compare-only runs nothing.
set -eu

STUDY=floor_walls
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
WORK=$ROOT/docs/reproduction/paper/floor
GRID=$ROOT/docs/reproduction/paper/runs/d70_rho1_v4.97_x0.5_s1
RUN=yes
. "$HERE/../common.sh"

while [ $# -gt 0 ]; do
    case "$1" in
        --grid) [ $# -ge 2 ] || unknown_option "$1"; GRID=$2; shift 2 ;;
        --compare-only) RUN=; shift ;;
        *) study_option "$@" || unknown_option "$1"; shift 2 ;;
    esac
done
need_impactdem

if [ -n "$RUN" ]; then
    for bed in deep wide; do
        mkdir -p "$WORK/$bed"
        [ -f "$WORK/$bed/plan.ini" ] || cp "$HERE/$bed.ini" "$WORK/$bed/plan.ini"
        "$IMPACTDEM" sweep "$WORK/$bed/plan.ini" --out "$WORK/$bed" --threads "$THREADS" --progress-every 600
    done
fi

# one row a bed: its size, the run's delta and t_s, the clearance between the
# stopped projectile's bottom and the floor, and delta against the grid's
row() { # NAME SUMMARY
    s=$2
    [ -f "$s" ] || return 0
    awk -v n="$1" -v d="$(value d "$s")" -v del="$(value delta "$s")" -v ts="$(value t_s "$s")" \
        -v tau="$(value tau_z "$s")" -v w="$(value width "$s")" -v top="$(value surface_y "$s")" \
        -v g="$(value grains "$s")" -v ref="$REF" -v floor_hit="$(value touched_floor "$s")" 'BEGIN {
        printf "%s,%.0f,%.1f,%d,%.2f,%.4f,%.2f,%.3f,%.3f,%.2f,%.4f,%.4f,%s\n", n, 1e3 * w, 1e3 * top, g, 1e3 * del,
            del / d, 1e3 * ts, ts / tau, (top - del) / d, (w / 2 - d / 2) / d, del / ref, log(del / ref) / log(70 / 20),
            floor_hit
    }'
}
mkdir -p "$WORK"
REF=$(value delta "$GRID/summary.json")
out=$WORK/results.csv
{
    echo "bed,width_mm,surface_mm,grains,delta_mm,delta_over_d,t_s_ms,t_s_over_tau_z,clearance_over_d,wall_gap_over_d,delta_over_grid,kappa_part,touched_floor"
    row grid "$GRID/summary.json"
    for bed in deep wide; do
        for s in "$WORK"/$bed/runs/*/summary.json; do row $bed "$s"; done
    done
} > "$out.tmp"
mv "$out.tmp" "$out"
cat "$out"
