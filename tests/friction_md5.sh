#!/bin/bash
# With mu = 0 everywhere the engine runs the frictionless kernel bit for bit:
# a 600-grain bed and one impact give the series.csv the engine gave before
# friction existed (md5 of the run made by the frictionless engine, main at
# a1b6b39), with the friction keys at their defaults and with every other
# friction key changed but mu = 0 (the Poisson ratio is the bed's material:
# --bed-differs).
set -eu
B=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
EXPECT=c38914f94e332177c251d9d519be4175
"$B" prepare --out "$T/bed.h5" --width 0.04 --grains 600 --seed 3 --threads 1 --quiet >/dev/null
run() { # dir, extra options
    local d=$1; shift
    "$B" impact --bed "$T/bed.h5" --d 0.006 --rho-ratio 1 --vi 1 --out "$T/$d" --threads 1 --quiet "$@" >/dev/null 2>&1
    md5sum < "$T/$d/series.csv" | cut -d' ' -f1
}
a=$(run plain)
b=$(run keys --set friction.model=linear_history --set friction.kt=1e6 --set friction.damping_ratio=0.3 \
    --set rotation.inertia=sphere --set material.poisson_ratio=0.3 --bed-differs)
echo "series.csv md5: defaults $a, friction keys set with mu = 0: $b, frictionless engine $EXPECT"
[ "$a" = "$EXPECT" ] && [ "$b" = "$EXPECT" ]
