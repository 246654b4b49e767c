#!/bin/bash
# With mu = 0 everywhere the engine runs the frictionless kernel bit for bit:
# a 600-grain bed and one impact give the frictionless engine's series.csv,
# with the friction keys at their defaults and with every other friction key
# changed but mu = 0 (the Poisson ratio is the bed's material:
# --bed-differs). EXPECT is the frictionless engine's md5 since each grain's
# touching neighbours come first in its rows (neighbour.c, contacts_first);
# before that, from a1b6b39 (before friction existed) on, c38914f9...: the
# order of a grain's force sum moved the last bits, and chaos the rest.
set -eu
B=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
EXPECT=8184dae7b7c1433fde573f4642533a83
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
