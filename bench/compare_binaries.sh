#!/bin/sh
# Two or more impactdem binaries on the same bed, interleaved round by round
# (so that a drift of the machine falls on all of them alike): ns per
# particle-step, the median of the rounds per binary and thread count, and
# each binary's ratio to the first.
#
# Each binary prepares (once, into its own folder of --cache) the settled
# bed of --grains grains that `bench` uses, so binaries whose bed files
# differ in version compare on the same packing.
#
# usage: bench/compare_binaries.sh [--grains N] [--cache DIR] [--rounds K]
#            [--steps S] [--threads "1 2"] [--impact] [--friction MU] BINARY BINARY...
set -eu
ROUNDS=5
STEPS=2000
THREADS="1 2"
GRAINS=30000
CACHE=${TMPDIR:-/tmp}/impactdem-bench-compare
IMPACT=""
FRICTION=""
while [ $# -gt 0 ]; do
    case "$1" in
        --grains) GRAINS=$2; shift 2 ;;
        --cache) CACHE=$2; shift 2 ;;
        --rounds) ROUNDS=$2; shift 2 ;;
        --steps) STEPS=$2; shift 2 ;;
        --threads) THREADS=$2; shift 2 ;;
        --impact) IMPACT=--impact; shift ;;
        --friction) FRICTION="--friction $2"; shift 2 ;;
        -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
        --*) echo "compare_binaries.sh: unknown option '$1'" >&2; exit 2 ;;
        *) break ;;
    esac
done
[ $# -ge 2 ] || { echo "compare_binaries.sh: give at least two binaries" >&2; exit 2; }
for b in "$@"; do [ -x "$b" ] || { echo "compare_binaries.sh: '$b' is not an executable" >&2; exit 2; }; done
RAW=$(mktemp)
trap 'rm -f "$RAW"' EXIT
i=0
for b in "$@"; do # each binary's bed, prepared outside the timed rounds
    mkdir -p "$CACHE/binary$i"
    "$b" bench --grains "$GRAINS" --cache "$CACHE/binary$i" --steps 1 --repeat 1 --quiet >/dev/null 2>&1 ||
        { echo "compare_binaries.sh: '$b' could not prepare its bed" >&2; exit 1; }
    i=$((i + 1))
done
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg); $(nproc) processors"
r=1
while [ $r -le "$ROUNDS" ]; do
    for t in $THREADS; do
        i=0
        for b in "$@"; do
            ns=$("$b" bench --grains "$GRAINS" --cache "$CACHE/binary$i" --threads "$t" --steps "$STEPS" --repeat 1 $IMPACT $FRICTION --quiet 2>&1 |
                 sed -n 's/^PERF.* ns_per_particle_step=\([0-9.]*\).*/\1/p')
            [ -n "$ns" ] || { echo "compare_binaries.sh: '$b' gave no PERF line" >&2; exit 1; }
            echo "$i $t $ns" >> "$RAW"
            i=$((i + 1))
        done
    done
    r=$((r + 1))
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
i=0
for b in "$@"; do echo "binary $i: $b ($("$b" --version 2>&1 | head -1))"; i=$((i + 1)); done
echo "binary threads median_ns min_ns max_ns ratio_to_binary_0"
sort -k1,1n -k2,2n -k3,3g "$RAW" | awk -v rounds="$ROUNDS" '
    { key = $1 " " $2; v[key, ++n[key]] = $3; if (!(key in seen)) { seen[key] = 1; keys[++nk] = key } }
    END {
        for (k = 1; k <= nk; k++) {
            key = keys[k]; c = n[key]
            med = (c % 2) ? v[key, (c + 1) / 2] : (v[key, c / 2] + v[key, c / 2 + 1]) / 2
            split(key, p, " "); m[p[1], p[2]] = med
            if (p[1] == 0) base[p[2]] = med
            printf "%s %s %.3f %.3f %.3f %.4f\n", p[1], p[2], med, v[key, 1], v[key, c], med / base[p[2]]
        }
    }'
