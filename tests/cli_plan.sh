#!/usr/bin/env bash
# `impactdem plan`: the experiment of issue 33 (a 12 mm steel ball, 7800 kg/m^3,
# dropped from 10 cm onto 1 mm glass beads) gives v_i = sqrt(2 g h) = 1.4 m/s,
# rho/rho_g = 7800/2520, and the bed the sweep's dry run gave the user for it
# (96 x 74.5 mm, 7459 grains); the kappa law's depth by hand (python, 200
# fixed-point steps of x = 0.489 R^0.702 12^0.146 (h/d + x)^0.346): 44.05 mm.
# Missing or contradictory inputs exit 2 and name the option.
set -u
bin=$1
fail=0
check() { # what, command...
    local what=$1; shift
    if ! "$@"; then echo "FAIL: $what"; fail=1; fi
}
out=$("$bin" plan --d 0.012 --density 7800 --drop-height 0.1 --json)
num() { printf '%s\n' "$out" | sed -n "s/^[[:space:]]*\"$1\":[[:space:]]*\([-0-9.e+]*\).*/\1/p"; }
near() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= t * (b < 0 ? -b : b)) }'; }
check "v_i = 1.4 m/s" near "$(num v_i)" 1.4 1e-12
check "rho_ratio = 7800/2520" near "$(num rho_ratio)" 3.0952380952380953 1e-12
check "grains 7459" test "$(num grains)" = 7459
check "bed width 96 mm" near "$(num bed_width)" 0.096 1e-9
check "bed height 74.5 mm" near "$(num bed_height)" 0.0745 1e-9
check "kappa-law depth 44.05 mm" near "$(num delta_kappa)" 0.04405 2e-3
# with friction: the same bed (sized from the frictionless depths, on the safe side), the
# frictional pass's cost (1.87 frictionless particle-steps on 1 thread: bench/NOTES.md, round 23)
plain_ns=$(num ns_per_particle_step)
out=$("$bin" plan --d 0.012 --density 7800 --drop-height 0.1 --set friction.mu=0.3 --json)
check "friction_mu 0.3" near "$(num friction_mu)" 0.3 1e-12
check "the same bed with friction" test "$(num grains)" = 7459
check "1.87 times the cost per particle-step" near "$(num ns_per_particle_step)" "$(awk -v a="$plain_ns" 'BEGIN { print 1.87 * a }')" 1e-9
check "the text says the depths are frictionless" bash -c "'$bin' plan --d 0.012 --density 7800 --drop-height 0.1 --set friction.mu=0.3 | grep -q 'frictionless estimates'"
refuse() { # what, args...: exit 2 and a message naming the option
    local what=$1 expect=$2; shift 2
    local err
    err=$("$bin" plan "$@" 2>&1 >/dev/null); local rc=$?
    if [ $rc -ne 2 ] || ! printf '%s' "$err" | grep -q -- "$expect"; then
        echo "FAIL: $what: exit $rc, '$err'"; fail=1
    fi
}
refuse "no --d" "--d" --rho-ratio 1 --vi 1
refuse "no density" "--rho-ratio or --density" --d 0.01 --vi 1
refuse "no speed" "--vi or --drop-height" --d 0.01 --rho-ratio 1
refuse "both densities" "--density both" --d 0.01 --rho-ratio 1 --density 2520 --vi 1
refuse "both speeds" "--drop-height both" --d 0.01 --rho-ratio 1 --vi 1 --drop-height 0.1
refuse "negative height" "--drop-height" --d 0.01 --rho-ratio 1 --drop-height -1
refuse "zero diameter" "--d" --d 0 --rho-ratio 1 --vi 1
refuse "twice --d" "given twice" --d 0.01 --d 0.02 --rho-ratio 1 --vi 1
exit $fail
