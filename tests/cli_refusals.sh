#!/usr/bin/env bash
# Command-line refusals: every bad argument, configuration or output path
# of prepare, impact, collide, config, inspect, export, render and analyze exits 2
# with a message naming the option or file and what is wrong, and writes
# nothing (the folder holds the same files before and after, and a good
# file named as output is left byte for byte). Counts the inputs tried.
#
#   bash tests/cli_refusals.sh IMPACTDEM_BINARY
set -u
bin="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
pass=0 fail=0

# A tiny bed for the commands that read one; a file where a folder should be.
"$bin" prepare --grains 20 --width 0.01 --out bed.h5 --threads 1 --quiet >/dev/null 2>&1 ||
    { echo "cli_refusals: cannot prepare the test bed"; exit 1; }
echo "not a folder" >afile
printf '[contact]\ngama = 1\n' >typo.ini
printf '[contact]\ngamma = nan\n' >nan.ini
printf '[integration]\ndt = 0\n' >zero.ini
printf '[impact]\nx0 = 2\n' >range.ini
printf '[contact]\ngamma 0.1\n' >malformed.ini
printf 't,z\n0,0\n' >series.csv
cksum_before=$(cksum bed.h5)

snapshot() { find . -mindepth 1 | LC_ALL=C sort | tr '\n' ' '; }
check() { # expected-message command...
    local want="$1"; shift
    local before out rc
    before=$(snapshot)
    out=$("$@" 2>&1 >/dev/null); rc=$?
    local after
    after=$(snapshot)
    if [ "$rc" -eq 2 ] && grep -qF -- "$want" <<<"$out" && [ "$before" = "$after" ]; then
        pass=$((pass + 1))
    else
        fail=$((fail + 1))
        echo "FAIL: '$*' exited $rc, message: $out (wanted exit 2 and '$want')"
        [ "$before" = "$after" ] || echo "      and it wrote: $(comm -13 <(tr ' ' '\n' <<<"$before") <(tr ' ' '\n' <<<"$after") | tr '\n' ' ')"
    fi
}

P=(prepare --grains 20 --width 0.01 --threads 1 --quiet)
I=(impact --bed bed.h5 --d 0.003 --rho-ratio 1 --vi 0.5 --threads 1 --quiet)
# prepare: required, non-numeric, negative, conflicting
check "--out is required" "$bin" prepare --grains 20 --width 0.01
check "--width must be positive" "$bin" prepare --grains 20 --out new.h5
check "--width 'abc' is not a finite number" "$bin" prepare --grains 20 --width abc --out new.h5
check "--width 'nan' is not a finite number" "$bin" prepare --grains 20 --width nan --out new.h5
check "--width 'inf' is not a finite number" "$bin" prepare --grains 20 --width inf --out new.h5
check "--width must be positive" "$bin" prepare --grains 20 --width -0.01 --out new.h5
check "--width must be positive" "$bin" prepare --grains 20 --width 0 --out new.h5
check "give exactly one of --height" "$bin" prepare --width 0.01 --out new.h5
check "give exactly one of --height" "$bin" prepare --width 0.01 --grains 20 --height 0.01 --out new.h5
check "--grains '2.5' is not an integer" "$bin" prepare --width 0.01 --grains 2.5 --out new.h5
check "--grains 'many' is not an integer" "$bin" prepare --width 0.01 --grains many --out new.h5
check "give exactly one of --height (> 0) and --grains (> 0)" "$bin" prepare --width 0.01 --grains -5 --out new.h5
check "must be positive" "$bin" prepare --width 0.01 --height -0.01 --grains 20 --out new.h5
check "grains <= 1e8" "$bin" prepare --width 0.01 --grains 1000000000 --out new.h5
check "--seed: bed.seed = 'x' must be an integer" "$bin" prepare --width 0.01 --grains 20 --seed x --out new.h5
check "unexpected argument 'extra'" "$bin" "${P[@]}" --out new.h5 extra
check "--threads" "$bin" "${P[@]}" --out new.h5 --threads 0
check "--threads 'two' is not an integer" "$bin" "${P[@]}" --out new.h5 --threads two
# prepare: configuration
check "unknown key 'gama'" "$bin" "${P[@]}" --out new.h5 --config typo.ini
check "typo.ini:2" "$bin" "${P[@]}" --out new.h5 --config typo.ini
check "contact.gamma = 'nan' is not finite" "$bin" "${P[@]}" --out new.h5 --config nan.ini
check "integration.dt = 0 is out of range" "$bin" "${P[@]}" --out new.h5 --config zero.ini
check "malformed.ini:2: malformed line" "$bin" "${P[@]}" --out new.h5 --config malformed.ini
check "cannot open configuration file 'missing.ini'" "$bin" "${P[@]}" --out new.h5 --config missing.ini
check "expected section.key=value" "$bin" "${P[@]}" --out new.h5 --set gamma=1
check "expected section.key=value" "$bin" "${P[@]}" --out new.h5 --set contact.gamma
check "unknown section [nope]" "$bin" "${P[@]}" --out new.h5 --set nope.x=1
check "contact.gamma = -1 is out of range" "$bin" "${P[@]}" --out new.h5 --set contact.gamma=-1
check "bed.diameter_min = 1.5 exceeds" "$bin" "${P[@]}" --out new.h5 --set bed.diameter_min=1.5
# prepare: unwritable output
check "--out '/proc/forbidden/bed.h5': no folder '/proc/forbidden'" "$bin" "${P[@]}" --out /proc/forbidden/bed.h5
check "--out '/proc/bed.h5': cannot create files in folder '/proc'" "$bin" "${P[@]}" --out /proc/bed.h5
check "--out 'afile/bed.h5': 'afile' is not a folder" "$bin" "${P[@]}" --out afile/bed.h5
check "--out '$tmp': names a folder, not a file" "$bin" "${P[@]}" --out "$tmp"
check "--out 'new.h5/': names a folder" "$bin" "${P[@]}" --out new.h5/
check "--out '': the path is empty" "$bin" "${P[@]}" --out ""

# impact: required, non-numeric, negative, out of range
check "--bed and --out are required" "$bin" impact --d 0.003 --vi 0.5 --out run
check "--bed and --out are required" "$bin" impact --bed bed.h5 --d 0.003 --vi 0.5
check "--d 'abc' is not a finite number" "$bin" "${I[@]}" --out run --d abc
check "impact.diameter = -0.003 is out of range" "$bin" "${I[@]}" --out run --d -0.003
check "impact.diameter = 0 is out of range" "$bin" "${I[@]}" --out run --d 0
check "--vi 'nan' is not a finite number" "$bin" "${I[@]}" --out run --vi nan
check "impact.impact_speed = -1 is out of range" "$bin" "${I[@]}" --out run --vi -1
check "impact.density_ratio = 0 is out of range" "$bin" "${I[@]}" --out run --rho-ratio 0
check "--rho-ratio '1,5' is not a finite number" "$bin" "${I[@]}" --out run --rho-ratio 1,5
check "impact.x0 = 2 is out of range" "$bin" "${I[@]}" --out run --x0 2
check "impact.x0 = 2 is out of range" "$bin" "${I[@]}" --out run --config range.ini
check "impact.snapshot_interval = -1 is out of range" "$bin" "${I[@]}" --out run --snapshot-every -1
check "projectile diameter 0.02 m is not smaller than the bed width" "$bin" "${I[@]}" --out run --d 0.02
check "unexpected argument 'more'" "$bin" "${I[@]}" --out run more
check "impact.max_time = 0 is out of range" "$bin" "${I[@]}" --out run --set impact.max_time=0
# impact: bad bed files
check "missing.h5': No such file" "$bin" impact --bed missing.h5 --d 0.003 --vi 0.5 --out run
check "series.csv': not an HDF5 file" "$bin" impact --bed series.csv --d 0.003 --vi 0.5 --out run
# impact: unwritable output folder
check "--out '/proc/forbidden': cannot create files in folder '/proc'" "$bin" "${I[@]}" --out /proc/forbidden
check "--out '/proc/forbidden/run': no folder '/proc/forbidden'" "$bin" "${I[@]}" --out /proc/forbidden/run
check "--out 'afile': exists and is not a folder" "$bin" "${I[@]}" --out afile
check "--out 'afile/run': 'afile' is not a folder" "$bin" "${I[@]}" --out afile/run

# collide, config
check "--vn is required" "$bin" collide
check "--vn 'fast' is not a finite number" "$bin" collide --vn fast
check "--d1 '-' is not a finite number" "$bin" collide --vn 1 --d1 -
check "not finite" "$bin" config --set integration.gravity=-inf
check "bed.grains = '2.5' must be an integer" "$bin" config --set bed.grains=2.5
# bed readers
check "a bed file (BED.h5) is required" "$bin" render --png out.png
check "series.csv': not an HDF5 file" "$bin" export series.csv --vtk out.vtp
check "--width-px 'big' is not an integer" "$bin" render bed.h5 --png out.png --width-px big
check "--d-range '30:20': needs 0 <= LO <= HI" "$bin" analyze . --d-range 30:20
check "--d-range '20': expected LO:HI" "$bin" analyze . --d-range 20

[ "$(cksum bed.h5)" = "$cksum_before" ] || { echo "FAIL: the bed file was modified"; fail=$((fail + 1)); }
echo "cli_refusals: $((pass + fail)) bad inputs: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
