#!/usr/bin/env bash
# A bed from `impactdem prepare` in a sweep: named by the plan (bed = FILE)
# or copied into beds/ under the tag the dry run prints, it is used; with
# parameters other than the plan's, the dry run refuses it exactly as the
# run does (docs/sweeps.md, "Beds").
set -u
bin="$1"; here="$(cd "$(dirname "$0")" && pwd)"
. "$here/common.sh"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
# one run, d = 4 mm at 0.3 m/s: the sweep's rules give it a 32 x 11 mm bed of 367 grains
run_keys='[impact]\nmax_time = 0.02\nstop_hold = 0.005\ncheckpoint_minutes = 0\n[integration]\nthreads = 1\n'
printf "[sweep]\nd = 0.004\nrho_ratio = 1\nvi = 0.3\nbed = prepared.h5\n$run_keys" >"$tmp/named.ini"
printf "[sweep]\nd = 0.004\nrho_ratio = 1\nvi = 0.3\n$run_keys" >"$tmp/made.ini"
"$bin" prepare --out "$tmp/prepared.h5" --width 0.032 --height 0.011 --threads 1 --quiet >/dev/null
expect "prepare made the bed" test -f "$tmp/prepared.h5"

# named: the dry run checks it, the sweep runs on it, as `impact` would
out=$("$bin" sweep "$tmp/named.ini" --dry-run --out "$tmp/n"); rc=$?
expect "dry run of a named bed exits 0" test "$rc" -eq 0
expect "dry run says the named bed is ok" grep -qE "file-prepared .* 367 .* named $tmp/prepared.h5, ok$" <<<"$out"
"$bin" sweep "$tmp/named.ini" --out "$tmp/n" --quiet; rc=$?
expect "sweep on the named bed exits 0" test "$rc" -eq 0
summary="$tmp/n/runs/d4_rho1_v0.3_x0.5_s1/summary.json"
expect "the summary names the bed file" grep -qF "\"file\":	\"$tmp/prepared.h5\"" "$summary"
expect "sweep.json names the bed file" test "$(run_field "$tmp/n/sweep.json" d4_rho1_v0.3_x0.5_s1 bed)" = "$tmp/prepared.h5"
"$bin" impact --bed "$tmp/prepared.h5" --d 0.004 --rho-ratio 1 --vi 0.3 --out "$tmp/impact" --quiet \
    --set impact.max_time=0.02 --set impact.stop_hold=0.005 --set impact.checkpoint_minutes=0 \
    --set integration.threads=1 >/dev/null
delta=$(json_num "$tmp/impact/summary.json" delta)
expect "impact gives a delta" test -n "$delta"
expect "the sweep's delta is the impact's, bit for bit" test "$(json_num "$summary" delta)" = "$delta"

# copied into beds/ under the sweep's own tag: reused, not refused, not remade
tag=$("$bin" sweep "$tmp/made.ini" --dry-run --out "$tmp/m" | awk '/^beds/ { getline; getline; print $1; exit }')
expect "the dry run prints the tag w32_h11_s1 (got '$tag')" test "$tag" = w32_h11_s1
mkdir -p "$tmp/m/beds" && cp "$tmp/prepared.h5" "$tmp/m/beds/bed-$tag.h5"
out=$("$bin" sweep "$tmp/made.ini" --dry-run --out "$tmp/m")
expect "dry run says the copied bed is ok" grep -qE "^  $tag .* exists, ok$" <<<"$out"
"$bin" sweep "$tmp/made.ini" --out "$tmp/m" --quiet; rc=$?
expect "sweep on the copied bed exits 0" test "$rc" -eq 0
expect "the copied bed is reused" test "$(json_num "$tmp/m/sweep.json" beds_reused)" = 1
expect "the copied bed is not remade" cmp -s "$tmp/prepared.h5" "$tmp/m/beds/bed-$tag.h5"
expect "no .failed beside it" test ! -e "$tmp/m/beds/bed-$tag.failed"
expect "its delta is the impact's" test "$(json_num "$tmp/m/runs/d4_rho1_v0.3_x0.5_s1/summary.json" delta)" = "$delta"

# another mass model than the bed's: refused at the load, dry run and run alike, naming the key
printf '[mass]\nmodel = sphere\n' | cat "$tmp/named.ini" - >"$tmp/sphere.ini"
dry=$("$bin" sweep "$tmp/sphere.ini" --dry-run 2>&1 >/dev/null); rc=$?
expect "dry run refuses a bed of another mass model: exit 2 ($rc)" test "$rc" -eq 2
expect "naming the key and the plan's line ($dry)" grep -qF "sphere.ini:5: [sweep] bed = $tmp/prepared.h5 cannot be used: it was prepared with other parameters than the plan's: mass.model = slab in the bed, sphere here" <<<"$dry"
real=$("$bin" sweep "$tmp/sphere.ini" --out "$tmp/s" 2>&1 >/dev/null); rc=$?
expect "the run refuses it too: exit 2 ($rc)" test "$rc" -eq 2
expect "with the same reason" test "$real" = "$dry"
expect "and runs nothing" test ! -e "$tmp/s/runs"

# a made bed of another protocol: shown REFUSED by the dry run, failed by the run, one reason
rm -rf "$tmp/m/runs"
printf '[bed]\nrest_speed = 0.004\n' | cat "$tmp/made.ini" - >"$tmp/rest.ini"
out=$("$bin" sweep "$tmp/rest.ini" --dry-run --out "$tmp/m"); rc=$?
expect "a refused made bed leaves the dry run at exit 0" test "$rc" -eq 0
why=$(grep -E "^  $tag " <<<"$out" | sed -n 's/.* exists, REFUSED: //p')
expect "the dry run shows it REFUSED naming bed.rest_speed ($why)" grep -qF "bed.rest_speed = 0.005 in the bed, 0.004 here" <<<"$why"
"$bin" sweep "$tmp/rest.ini" --out "$tmp/m" --quiet 2>/dev/null; rc=$?
expect "the run fails its runs on it: exit 1" test "$rc" -eq 1
expect "the run's reason is the dry run's" grep -qF "cannot be used: $why;" "$tmp/m/beds/bed-$tag.failed"

# what the load refuses, naming the plan's line
check() { # expected-message plan
    local out rc
    out=$("$bin" sweep "$2" --dry-run 2>&1 >/dev/null); rc=$?
    if [ "$rc" -eq 2 ] && grep -qF -- "$1" <<<"$out"; then ok; else bad "'$2' exited $rc: $out (wanted '$1')"; fi
}
sed 's/^vi = 0.3$/vi = 0.3\nseeds = 1, 2/' "$tmp/named.ini" >"$tmp/seeds.ini"
check "seeds.ini:5: [sweep] seeds cannot be given with bed = (line 6): a named bed is one packing" "$tmp/seeds.ini"
sed 's/^bed = .*/bed = missing.h5/' "$tmp/named.ini" >"$tmp/missing.ini"
check "missing.ini:5: [sweep] bed: cannot open bed file '$tmp/missing.h5'" "$tmp/missing.ini"
mkdir "$tmp/folder.h5"
sed 's/^bed = .*/bed = folder.h5/' "$tmp/named.ini" >"$tmp/folder.ini"
check "folder.ini:5: [sweep] bed: cannot open bed file '$tmp/folder.h5': it is a folder" "$tmp/folder.ini"
finish
