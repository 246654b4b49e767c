#!/bin/sh
# The standard benchmark table of bench/NOTES.md, appended as CSV rows to
# bench/results/<machine>.csv: a settled bed at rest and with the projectile,
# on 1 and 2 threads, and the size scaling from 10^4 to 3x10^5 grains (the
# 30,000-grain bed tiled side by side, `bench --tile`). Beds are prepared
# once and cached in --cache (the first run takes a while).
#
# usage: bench/run_suite.sh [--impactdem PATH] [--cache DIR] [--repeat K] [--steps S] [--machine NAME]
#            [--threads "1 2"]   (the scaling rows run on the first thread count)
set -eu
HERE=$(cd "$(dirname "$0")" && pwd)
IMPACTDEM=${IMPACTDEM:-$HERE/../build/impactdem}
CACHE=${TMPDIR:-/tmp}/impactdem-bench
REPEAT=5
STEPS=1000
MACHINE=$(hostname)
THREADS="1 2"
while [ $# -gt 0 ]; do
    case "$1" in
        --impactdem) IMPACTDEM=$2; shift 2 ;;
        --cache) CACHE=$2; shift 2 ;;
        --repeat) REPEAT=$2; shift 2 ;;
        --steps) STEPS=$2; shift 2 ;;
        --machine) MACHINE=$2; shift 2 ;;
        --threads) THREADS=$2; shift 2 ;;
        -h|--help) sed -n '2,10p' "$0"; exit 0 ;;
        *) echo "run_suite.sh: unknown argument '$1'" >&2; exit 2 ;;
    esac
done
OUT=$HERE/results/$MACHINE.csv
COMMIT=$(git -C "$HERE" rev-parse --short HEAD 2>/dev/null || echo unknown)
[ -f "$OUT" ] || echo "date,commit,machine,bed_grains,mode,threads,steps,repeat,ns_median,ns_min,ns_max,load,notes" > "$OUT"

run() { # grains tile mode threads note
    flag=""
    [ "$3" = impact ] && flag=--impact
    load=$(cut -d' ' -f1 /proc/loadavg)
    line=$("$IMPACTDEM" bench --grains "$1" --tile "$2" --threads "$4" --steps "$STEPS" \
        --repeat "$REPEAT" --cache "$CACHE" $flag --quiet | grep '^PERF')
    echo "$line"
    echo "$line" | awk -v d="$(date +%F)" -v c="$COMMIT" -v m="$MACHINE" -v r="$REPEAT" -v l="$load" -v note="$5" '{
        for (i = 2; i <= NF; i++) { split($i, kv, "="); v[kv[1]] = kv[2] }
        printf "%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,\"%s\"\n", d, c, m, v["grains"], v["mode"], v["threads"], v["steps"], r,
            v["ns_per_particle_step"], v["min"], v["max"], l, note }' >> "$OUT"
}

for t in $THREADS; do
    run 30000 1 rest "$t" "30k bed"
    run 30000 1 impact "$t" "30k bed, 30 d_g at 2 m/s"
done
t=${THREADS%% *}
run 10000 1 rest "$t" "scaling"
run 30000 3 rest "$t" "scaling: 3 tiles of the 30k bed"
run 30000 10 rest "$t" "scaling: 10 tiles of the 30k bed"
echo "appended to $OUT"
