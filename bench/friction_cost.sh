#!/bin/sh
# The frictional pass against the frictionless one on the same settled bed:
# `impactdem bench --friction MU` for each coefficient, interleaved round by
# round (so that a drift of the machine falls on all of them alike), ns per
# particle-step, the median of the rounds per coefficient and thread count,
# each coefficient's ratio to the first, the 2-thread speed-up of each, and
# the bytes per grain of each world. Targets of issue 30: the frictional
# pass at most 1.6 times the frictionless on 1 thread, with the same
# 2-thread scaling (docs/friction/plan.md, bench/NOTES.md).
#
# --impact times bench's impact (a 30 d_g projectile entering the bed at
# 2 m/s) instead of the bed at rest.
#
# usage: bench/friction_cost.sh [--grains N] [--rounds K] [--steps S]
#            [--threads "1 2"] [--mu "0 0.3"] [--impact] [--cache DIR] [--impactdem PATH]
set -eu
ROUNDS=5
STEPS=2000
THREADS="1 2"
MUS="0 0.3"
GRAINS=30000
IMPACT=""
HERE=$(cd "$(dirname "$0")" && pwd)
IMPACTDEM=${IMPACTDEM:-$HERE/../build/impactdem}
CACHE=${TMPDIR:-/tmp}/impactdem-bench-friction
while [ $# -gt 0 ]; do
    case "$1" in
        --grains) GRAINS=$2; shift 2 ;;
        --rounds) ROUNDS=$2; shift 2 ;;
        --steps) STEPS=$2; shift 2 ;;
        --threads) THREADS=$2; shift 2 ;;
        --mu) MUS=$2; shift 2 ;;
        --impact) IMPACT=--impact; shift ;;
        --cache) CACHE=$2; shift 2 ;;
        --impactdem) IMPACTDEM=$2; shift 2 ;;
        -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
        *) echo "friction_cost.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
    esac
done
[ -x "$IMPACTDEM" ] || { echo "friction_cost.sh: no impactdem at '$IMPACTDEM'" >&2; exit 2; }
RAW=$(mktemp)
trap 'rm -f "$RAW"' EXIT
mkdir -p "$CACHE"
# the bed, prepared outside the timed rounds
"$IMPACTDEM" bench --grains "$GRAINS" --cache "$CACHE" --steps 1 --repeat 1 --quiet >/dev/null 2>&1 ||
    { echo "friction_cost.sh: could not prepare the bed" >&2; exit 1; }
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg); $(nproc) processors"
r=1
while [ $r -le "$ROUNDS" ]; do
    for t in $THREADS; do
        for mu in $MUS; do
            line=$("$IMPACTDEM" bench --grains "$GRAINS" --cache "$CACHE" --threads "$t" --steps "$STEPS" --repeat 1 \
                   --friction "$mu" $IMPACT --quiet 2>&1 | grep '^PERF') ||
                { echo "friction_cost.sh: no PERF line (mu $mu, $t threads)" >&2; exit 1; }
            ns=$(echo "$line" | sed -n 's/.* ns_per_particle_step=\([0-9.]*\).*/\1/p')
            bytes=$(echo "$line" | sed -n 's/.* bytes_per_grain=\([0-9]*\).*/\1/p')
            echo "$mu $t $ns $bytes" >> "$RAW"
            echo "  round $r: mu $mu, $t threads: $ns ns per particle-step" >&2
        done
    done
    r=$((r + 1))
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "$GRAINS grains, ${IMPACT:-at rest}, $STEPS steps a round, $ROUNDS rounds ($IMPACTDEM)"
echo "mu threads median_ns min_ns max_ns ratio_to_mu_$(echo "$MUS" | cut -d' ' -f1) speedup_over_1_thread bytes_per_grain"
sort -k1,1g -k2,2n -k3,3g "$RAW" | awk -v mus="$MUS" '
    { key = $1 " " $2; v[key, ++n[key]] = $3; b[key] = $4; if (!(key in seen)) { seen[key] = 1; keys[++nk] = key } }
    END {
        split(mus, mu, " ")
        for (k = 1; k <= nk; k++) {
            key = keys[k]; c = n[key]
            med[key] = (c % 2) ? v[key, (c + 1) / 2] : (v[key, c / 2] + v[key, c / 2 + 1]) / 2
        }
        for (k = 1; k <= nk; k++) {
            key = keys[k]; split(key, p, " ")
            base = med[mu[1] " " p[2]]; one = med[p[1] " 1"]
            printf "%s %s %.3f %.3f %.3f %.4f %s %s\n", p[1], p[2], med[key], v[key, 1], v[key, n[key]],
                   med[key] / base, (one > 0 ? sprintf("%.3f", one / med[key]) : "-"), b[key]
        }
    }'
