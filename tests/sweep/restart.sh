#!/usr/bin/env bash
# Sweep restart semantics on three tiny runs: a rerun skips done runs, reruns
# exactly the ones whose results were deleted (with two local workers) or
# damaged (kept as summary.damaged.json) and reproduces them bit for bit; a
# failing run is recorded (failed.json,
# sweep.json) while the others finish, is kept on a rerun and retried with
# --retry-failed.
set -u
bin="$1"; here="$(cd "$(dirname "$0")" && pwd)"
. "$here/common.sh"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
A="$tmp/A"
t0=$(date +%s.%N)
"$bin" sweep "$here/tiny.ini" --out "$A" --quiet; rc=$?
expect "first sweep exits 0 (got $rc)" test "$rc" -eq 0
runs="d4_rho1_v0.3_x0.5_s1 d4_rho1_v0.6_x0.5_s1 d4_rho1_v1_x0.5_s1"
for r in $runs; do expect "$r has summary.json" test -f "$A/runs/$r/summary.json"; done
expect "one bed" test "$(ls "$A"/beds/*.h5 | wc -l)" -eq 1
expect "sweep.json: 3 ran" test "$(json_num "$A/sweep.json" ran)" = 3
expect "no claims or lock left" test ! -e "$A/sweep.lock" -a ! -e "$A/claims"
# a sweep with nothing left to do leaves the record as it was, byte for byte
cp "$A/sweep.json" "$tmp/record.json"
"$bin" sweep "$here/tiny.ini" --out "$A" --quiet; rc=$?
expect "sweep with nothing to do exits 0 (got $rc)" test "$rc" -eq 0
expect "sweep with nothing to do leaves sweep.json unchanged" cmp -s "$tmp/record.json" "$A/sweep.json"
cp -r "$A/runs" "$tmp/first"
bed=$(ls "$A"/beds/*.h5)
bed_mtime=$(stat -c %Y.%y "$bed")
kept_mtime=$(stat -c %y "$A/runs/d4_rho1_v0.3_x0.5_s1/summary.json")
rm "$A/runs/d4_rho1_v0.6_x0.5_s1/summary.json"
rm -rf "$A/runs/d4_rho1_v1_x0.5_s1"
"$bin" sweep "$here/tiny.ini" --out "$A" --workers 2 --quiet; rc=$?
expect "second sweep exits 0 (got $rc)" test "$rc" -eq 0
j="$A/sweep.json"
expect "sweep.json: 2 ran" test "$(json_num "$j" ran)" = 2
expect "sweep.json: 1 skipped" test "$(json_num "$j" skipped_done)" = 1
# the record of the first sweep survives the second: one history entry each,
# in order, and the total wall time is theirs
expect "sweep.json: this sweep's ran, then each invocation's (3, then 2)" \
    test "$(grep -E '"ran":' "$j" | sed -E 's/.*:[[:space:]]*([0-9]+).*/\1/' | tr '\n' ' ')" = "2 3 2 "
walls=$(awk '/"invocations":/ { h = 1 } h && /"wall_seconds":/ { gsub(/[^0-9.e+-]/, "", $2); s += $2 } END { printf "%.17g", s }' "$j")
expect "sweep.json: total wall time is the invocations' sum ($walls)" \
    awk -v a="$(json_num "$j" wall_seconds_all_invocations)" -v b="$walls" 'BEGIN { exit !(a > 0 && (a - b) ^ 2 < 1e-12 * a * a) }'
expect "sweep.json: bed reused" test "$(json_num "$j" beds_reused)" = 1
expect "kept run skipped" test "$(run_field "$j" d4_rho1_v0.3_x0.5_s1 action)" = "skipped (done)"
expect "deleted summary: ran" test "$(run_field "$j" d4_rho1_v0.6_x0.5_s1 action)" = "ran"
expect "deleted folder: ran" test "$(run_field "$j" d4_rho1_v1_x0.5_s1 action)" = "ran"
expect "kept run untouched" test "$(stat -c %y "$A/runs/d4_rho1_v0.3_x0.5_s1/summary.json")" = "$kept_mtime"
expect "bed not rewritten" test "$(stat -c %Y.%y "$bed")" = "$bed_mtime"
for r in $runs; do
    expect "$r: series.csv bit for bit" cmp -s "$tmp/first/$r/series.csv" "$A/runs/$r/series.csv"
    [ -f "$tmp/first/$r/summary.json" ] &&
        expect "$r: same delta" test "$(json_num "$tmp/first/$r/summary.json" delta)" = "$(json_num "$A/runs/$r/summary.json" delta)"
done
# damaged summaries are never counted done: truncated, or one value altered
# (the seal sees it), each is kept as summary.damaged.json and the run made
# again, bit for bit; analyze then counts all three
truncate -s 100 "$A/runs/d4_rho1_v0.6_x0.5_s1/summary.json"
sed -i -E '0,/"delta":/s/("delta":[[:space:]]*)[0-9]/\19/' "$A/runs/d4_rho1_v1_x0.5_s1/summary.json"
cp "$A/runs/d4_rho1_v0.6_x0.5_s1/summary.json" "$tmp/damaged.json"
expect "dry run: 2 summaries damaged, to rerun" \
    test "$("$bin" sweep "$here/tiny.ini" --dry-run --out "$A" | grep -c 'to rerun (summary damaged)$')" -eq 2
"$bin" sweep "$here/tiny.ini" --out "$A" --quiet; rc=$?
expect "sweep over damaged summaries exits 0 (got $rc)" test "$rc" -eq 0
expect "sweep.json: the 2 reruns counted as ran" test "$(json_num "$A/sweep.json" ran)" = 2
expect "sweep.json: ... over a damaged summary" test "$(json_num "$A/sweep.json" rerun_damaged)" = 2
for r in d4_rho1_v0.6_x0.5_s1 d4_rho1_v1_x0.5_s1; do
    expect "$r: damaged summary rerun" test "$(run_field "$A/sweep.json" $r action)" = "rerun (summary damaged)"
    expect "$r: the damaged summary is kept aside" test -f "$A/runs/$r/summary.damaged.json"
    expect "$r: rerun gives the same delta" \
        test "$(json_num "$tmp/first/$r/summary.json" delta)" = "$(json_num "$A/runs/$r/summary.json" delta)"
    expect "$r: rerun gives series.csv bit for bit" cmp -s "$tmp/first/$r/series.csv" "$A/runs/$r/series.csv"
done
expect "the truncated summary is kept byte for byte" cmp -s "$tmp/damaged.json" "$A/runs/d4_rho1_v0.6_x0.5_s1/summary.damaged.json"
expect "analyze counts the 3 runs, none skipped" grep -q 'analyze: 3 runs, 0 failed, 0 skipped' <("$bin" analyze "$A/runs" 2>/dev/null)
expect "dry run sees 3 done" test "$("$bin" sweep "$here/tiny.ini" --dry-run --out "$A" | grep -c ' done$')" -eq 3
# a run finished under other bed rules is listed with the bed it ran on
s="$A/runs/d4_rho1_v1_x0.5_s1/summary.json"; cp "$s" "$tmp/summary.keep"
unseal "$s"
sed -i 's#/bed-[^"]*\.h5"#/bed-w99_h9_s1.h5"#' "$s"
expect "dry run names the bed a run ran on" test "$("$bin" sweep "$here/tiny.ini" --dry-run --out "$A" | grep -c 'd4_rho1_v1_x0.5_s1 .* done (ran on w99_h9_s1)$')" -eq 1
cp "$tmp/summary.keep" "$s"
# a bed made again by a preparation that changed (here: a done run's record
# of its bed altered) is not mixed with the runs made on the old one: the
# run left to make fails, naming the run and both beds' numbers
D="$tmp/D"; cp -r "$A" "$D"
s="$D/runs/d4_rho1_v0.3_x0.5_s1/summary.json"
unseal "$s"
sed -i -E 's/("packing_fraction":[[:space:]]*)[0-9.eE+-]+/\10.5/' "$s"
rm -rf "$D/runs/d4_rho1_v1_x0.5_s1"
"$bin" sweep "$here/tiny.ini" --out "$D" --quiet 2>"$tmp/err"; rc=$?
expect "a bed unlike the done runs' one: exit 1 (got $rc)" test "$rc" -eq 1
expect "... the run left fails, naming the run that used the old bed" \
    grep -q 'not the one run d4_rho1_v0.3_x0.5_s1 ran on (484 grains, packing fraction 0.5' "$D/runs/d4_rho1_v1_x0.5_s1/failed.json"
expect "... and makes no summary" test ! -e "$D/runs/d4_rho1_v1_x0.5_s1/summary.json"
expect "... the other done run is kept" cmp -s "$A/runs/d4_rho1_v0.6_x0.5_s1/summary.json" "$D/runs/d4_rho1_v0.6_x0.5_s1/summary.json"
# ... but the same bed is not refused because a summary printed its numbers
# with fewer digits (cJSON keeps 15 where they read back within a rounding;
# 14 here, so that the value surely differs in its last bits), nor by a
# damaged summary on it, which is made again instead of believed
S="$tmp/S"; cp -r "$A" "$S"
s="$S/runs/d4_rho1_v0.3_x0.5_s1/summary.json"
unseal "$s"
awk '/"(packing_fraction|surface_y)":/ { split($0, kv, ":"); v = kv[2]; sub(/,.*/, "", v); sub(/:[[:space:]]*[0-9.eE+-]+/, ": " sprintf("%.14g", v + 0)) } { print }' "$s" >"$s.new" && mv "$s.new" "$s"
expect "the record rewritten to 14 digits" test "$(grep -cE '"(packing_fraction|surface_y)": [0-9.e-]+,' "$s")" = 2
sed -i -E '0,/"delta":/s/("delta":[[:space:]]*)[0-9]/\19/' "$S/runs/d4_rho1_v0.6_x0.5_s1/summary.json"
rm -rf "$S/runs/d4_rho1_v1_x0.5_s1"
"$bin" sweep "$here/tiny.ini" --out "$S" --quiet 2>"$tmp/err"; rc=$?
expect "the same bed, recorded to 14 digits, beside a damaged summary: exit 0 (got $rc: $(head -c 300 "$tmp/err"))" test "$rc" -eq 0
expect "... the run left made on it, bit for bit" cmp -s "$tmp/first/d4_rho1_v1_x0.5_s1/series.csv" "$S/runs/d4_rho1_v1_x0.5_s1/series.csv"
expect "... the damaged one made again" test "$(run_field "$S/sweep.json" d4_rho1_v0.6_x0.5_s1 action)" = "rerun (summary damaged)"
# a sweep.json that does not parse is kept aside, not overwritten
head -c 200 "$S/sweep.json" >"$tmp/cut.json"; cp "$tmp/cut.json" "$S/sweep.json"
"$bin" sweep "$here/tiny.ini" --out "$S" --quiet 2>/dev/null
expect "a damaged sweep.json is kept as sweep.damaged.json" cmp -s "$tmp/cut.json" "$S/sweep.damaged.json"
expect "... and the new record starts its history again" test "$(grep -c '"finished":' "$S/sweep.json")" = 2

# a failing run, on a copy of the same bed
F="$tmp/F"; mkdir -p "$F/beds"; cp "$bed" "$F/beds/"
"$bin" sweep "$here/fail.ini" --out "$F" --quiet 2>"$tmp/err"; rc=$?
expect "failing sweep exits 1 (got $rc)" test "$rc" -eq 1
expect "exit message names the failures" grep -q "1 of 2 runs failed" "$tmp/err"
bad_run=d4_rho1_v1_x0.01_s1 good_run=d4_rho1_v1_x0.5_s1
expect "failed.json written" grep -q "across a wall" "$F/runs/$bad_run/failed.json"
expect "no summary for the failed run" test ! -e "$F/runs/$bad_run/summary.json"
expect "the other run finished" test -f "$F/runs/$good_run/summary.json"
expect "sweep.json: failed" test "$(run_field "$F/sweep.json" $bad_run status)" = failed
expect "sweep.json: reason" grep -q '"reason":.*across a wall' "$F/sweep.json"
expect "sweep.json: other done" test "$(run_field "$F/sweep.json" $good_run status)" = done
expect "the bed was reused" test "$(json_num "$F/sweep.json" beds_reused)" = 1
expect "same bed, same run, same bytes" cmp -s "$F/runs/$good_run/series.csv" "$A/runs/d4_rho1_v1_x0.5_s1/series.csv"
"$bin" sweep "$here/fail.ini" --out "$F" --quiet 2>/dev/null; rc=$?
expect "rerun exits 1" test "$rc" -eq 1
expect "rerun keeps the failure" test "$(json_num "$F/sweep.json" skipped_failed)" = 1
expect "rerun runs nothing" test "$(json_num "$F/sweep.json" ran)" = 0
"$bin" sweep "$here/fail.ini" --out "$F" --quiet --retry-failed 2>/dev/null; rc=$?
expect "retry exits 1 (fails again)" test "$rc" -eq 1
expect "retry reran it" test "$(run_field "$F/sweep.json" $bad_run action)" = retried
expect "retry: still failed" test "$(run_field "$F/sweep.json" $bad_run status)" = failed
# another sweep holding the folder is refused
echo "1 $(hostname)" > "$F/sweep.lock"
"$bin" sweep "$here/fail.ini" --out "$F" --quiet 2>"$tmp/err"; rc=$?
expect "locked folder refused" grep -q "another sweep (pid 1" "$tmp/err"
# the ETA of a continued sweep comes from the finished runs' own speed: one
# done run made to say 200000 steps at 1e5 ns per particle-step; the three
# runs have the same estimated cost, so the two left on two workers need
# grains x 200000 x 1e5 ns = 9680 s for 484 grains, whatever that cost is
E="$tmp/E"
mkdir -p "$E/runs"
cp -r "$A/beds" "$E/"
cp -r "$tmp/first/d4_rho1_v0.3_x0.5_s1" "$E/runs/"
s="$E/runs/d4_rho1_v0.3_x0.5_s1/summary.json"
unseal "$s"
sed -i -E 's/"steps":[[:space:]]*[0-9]+/"steps": 200000/; s/"ns_per_particle_step":[[:space:]]*[0-9.e+-]+/"ns_per_particle_step": 100000/' "$s"
grains=$(json_num "$s" grains)
want=$(awk -v g="$grains" 'BEGIN { e = g * 200000 * 1e5 * 1e-9; printf "ETA %dh%02dm%02ds", e / 3600, (e / 60) % 60, e % 60 }')
"$bin" sweep "$here/tiny.ini" --out "$E" --workers 2 > "$tmp/eta.log" 2>&1
got=$(grep -m1 -o 'ETA [0-9hms]*' "$tmp/eta.log")
expect "ETA from the done run's speed: $want (got $got)" test "$got" = "$want"
echo "measured: $(awk -v a="$(date +%s.%N)" -v b="$t0" "BEGIN{printf \"%.1f\", a - b}") s"
finish
