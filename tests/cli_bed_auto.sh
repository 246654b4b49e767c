#!/usr/bin/env bash
# `impact --bed auto` (issue 33): a 6 mm glass disc dropped from 2 cm. By
# hand: v_i = sqrt(2 g h) = 0.626099 m/s; the bed 8 d = 48 mm wide; eq. (2.1)
# (delta/d = 0.92 (H/d)^0.31 at rho = rho_g, H = h + delta, by fixed point
# in awk) gives 8.995 mm, the kappa law less, so the bed is 8.995 + 1.5 d =
# 17.995 mm rounded up to 18 mm deep, and holds 0.83 W H / (pi/4 <d^2>) =
# 901 grains (<d^2> = 1.0133 mm^2 for diameters uniform in 0.8-1.2 mm).
# The second run finds the bed in the cache; --density and --drop-height are
# --rho-ratio and --vi; every run draws zt.png; a folder holding a run is
# refused before any bed is prepared.
set -u
bin=$1
fail=0
check() { local what=$1; shift; if ! "$@"; then echo "FAIL: $what"; fail=1; fi; }
near() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= t * (b < 0 ? -b : b)) }'; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
delta=$(awk 'BEGIN { d = 0.006; h = 0.02; x = d; for (i = 0; i < 500; i++) x = d * 0.92 * exp(0.31 * log((h + x) / d)); printf "%.12g\n", x }')
check "eq. (2.1) by hand is 8.995 mm" near "$delta" 0.008995 2e-4
run() { "$bin" impact --bed auto --bed-cache "$tmp/cache" --d 0.006 --threads 1 "$@"; }
run --density 2520 --drop-height 0.02 --out r1 --quiet --json > r1.json 2> r1.err
check "first run: exit 0" test $? -eq 0
num() { sed -n "s/^[[:space:]]*\"$2\":[[:space:]]*\([-0-9.e+]*\).*/\1/p" "$1" | head -n 1; }
check "v_i requested = sqrt(2 g h)" near "$(sed -n 's/.*"v_i_requested":[[:space:]]*\([-0-9.e+]*\).*/\1/p' r1/summary.json)" 0.6260990337 1e-9
check "eq. (2.1) printed as by hand" near "$(num r1.json delta_eq21)" "$delta" 1e-9
check "one bed in the cache" test "$(ls cache | grep -c '\.h5$')" -eq 1
bed=$(ls cache/*.h5)
check "bed named 48 x 18 mm, seed 1" grep -q 'bed-w48_h18_s1-' <<< "$bed"
check "bed of 901 grains" test "$(num r1.json grains)" = 901
check "zt.png is a PNG" grep -q PNG <(head -c 8 r1/zt.png)
check "zt.gp kept to redraw it" test -s r1/zt.gp
before=$(stat -c %Y "$bed")
run --rho-ratio 1 --vi 0.6260990337 --out r2 2> r2.err > /dev/null
check "second run: exit 0" test $? -eq 0
check "second run: the bed from the cache" grep -q "from the cache" r2.err
check "the cached bed untouched" test "$(stat -c %Y "$bed")" = "$before"
# a reused folder is refused before a bed is prepared (a new cache stays empty)
"$bin" impact --bed auto --bed-cache "$tmp/cache2" --d 0.006 --rho-ratio 1 --vi 0.6 --out r1 --quiet 2> r3.err
check "reused folder: exit 2" test $? -eq 2
check "reused folder: named" grep -q "finished run" r3.err
check "reused folder: no bed prepared" test ! -e "$tmp/cache2"
"$bin" impact --bed auto --bed-cache "$tmp/cache" --d 0.006 --out r4 --quiet 2> r4.err
check "no density nor speed: exit 2" test $? -eq 2
check "no density nor speed: named" grep -q -- "--rho-ratio or --density" r4.err
check "no density nor speed: nothing written" test ! -e r4
"$bin" impact --bed "$bed" --bed-cache "$tmp/cache" --d 0.006 --rho-ratio 1 --vi 0.6 --out r5 --quiet 2> r5.err
check "--bed-cache without auto: exit 2" test $? -eq 2
exit $fail
