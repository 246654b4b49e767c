#!/usr/bin/env bash
# Property test of the refusals (docs/reliability.md): random bad arguments
# of thirteen commands (those that write files, and plan) and random damage
# to each kind of input file (bed, checkpoint, summary, plan,
# configuration), from a fixed seed. For each, one of two outcomes:
#   - refused: exit 2, and the folder is as it was (the name, type and
#     sha256 of every file);
#   - accepted: exit 0, and the result equals the undamaged input's.
# Anything else (exit 1, a crash, a changed folder, another result) fails.
# Sealed files (beds, checkpoints, summaries) get byte damage: a
# truncation, a flipped byte, appended bytes, a zeroed range. Text files
# (configurations, plans) carry no seal: a changed digit is another valid
# file, so they get the damage a strict reader must see instead: a NUL
# byte, a line given twice, an indented line, an over-long line, the
# whole file twice, binary junk appended.
#
#   bash tests/property_refusals.sh IMPACTDEM_BINARY [SEED] [CASES_PER_KIND]
set -u
bin="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
RANDOM=${2:-28}
per_kind=${3:-20}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
pass=0 fail=0 refused=0 accepted=0

# ---------------------------------------------------------------- inputs
R=(--d 0.003 --rho-ratio 1 --vi 0.5 --threads 1 --quiet)
C=(--set impact.max_time=0.1 --set impact.stop_speed=1e-9 --set impact.checkpoint_minutes=0.0002)
mkdir base && cd base || exit 1
"$bin" prepare --grains 20 --width 0.01 --out bed.h5 --threads 1 --quiet >/dev/null 2>&1 || { echo "cannot prepare"; exit 1; }
"$bin" impact --bed bed.h5 "${R[@]}" --set impact.max_time=0.005 --out done >/dev/null 2>&1 || { echo "no run"; exit 1; }
"$bin" impact --bed bed.h5 "${R[@]}" "${C[@]}" --out full >/dev/null 2>&1 || { echo "no full run"; exit 1; }
"$bin" impact --bed bed.h5 "${R[@]}" "${C[@]}" --out cut >/dev/null 2>&1 &
pid=$!
for _ in $(seq 1 500); do [ -f cut/checkpoint.h5 ] && break; sleep 0.01; done
kill -TERM "$pid"; wait "$pid"
[ -f cut/checkpoint.h5 ] && [ ! -e cut/summary.json ] || { echo "cannot make the interrupted run"; exit 1; }
printf '; a tiny plan\n[sweep]\nd = 0.003\nrho_ratio = 1\nvi = 0.3,\n     0.5\n\n[impact]\nmax_time = 0.005\n' >plan.ini
printf '# a configuration\n[contact]\ngamma = 0.06\n\n[impact]\nmax_time = 0.5\nstop_hold = 0.01\n' >good.ini
mknod dev c 1 3 && mkfifo fifo && ln -s bed.h5 link.h5 && mkdir folder && echo "not a folder" >afile || exit 1
# the inputs of import, movie and fit: a LAMMPS data file, a run's frames, a trajectory (eq. (4.2) sampled)
"$bin" export bed.h5 --lammps bed.data --quiet || { echo "cannot export"; exit 1; }
"$bin" impact --bed bed.h5 "${R[@]}" --set impact.max_time=0.004 --snapshot-every 0.001 --out snaps >/dev/null 2>&1 &&
    [ -s snaps/frames/frames.idmf ] || { echo "no run with frames"; exit 1; }
"$bin" model --d 0.02 --rho-ratio 1 --vi 1 --samples 120 |
    awk 'BEGIN { print "t,z,v" } $1 ~ /^[0-9.e-]+$/ && NF == 3 { print $1 "," $2 "," $3 }' >traj.csv
[ "$(wc -l <traj.csv)" -ge 100 ] || { echo "no trajectory"; exit 1; }
cd ..

# the undamaged inputs' results
ref_inspect=$(cd base && "$bin" inspect bed.h5 --json 2>/dev/null)
ref_config=$(cd base && "$bin" config --config good.ini --json 2>/dev/null)
# a plan's result is its runs and beds: a value listed twice is one run ("N duplicate runs listed once")
dry_run() {
    local rc
    "$bin" sweep plan.ini --dry-run >"$tmp/dry.txt" 2>/dev/null; rc=$?
    sed -E 's/ \([0-9]+ duplicate runs? listed once\)//' "$tmp/dry.txt"
    return $rc
}
ref_plan=$(cd base && dry_run)
ref_analyze=$(cd base && "$bin" analyze done 2>/dev/null)
[ -n "$ref_inspect" ] && [ -n "$ref_config" ] && [ -n "$ref_plan" ] && [ -n "$ref_analyze" ] || { echo "no references"; exit 1; }

snapshot() {
    find . -mindepth 1 -printf '%y %p\n' | LC_ALL=C sort
    find . -type f -print0 | LC_ALL=C sort -z | xargs -0 -r sha256sum
}
# outcome WHAT RC BEFORE AFTER ACCEPTED_OK: the property
trace="" # every case, listed in $TRACE_FILE if set (to replay one; a summary's damage depends on its length)
outcome() {
    local what="$1" rc="$2" before="$3" after="$4" same="$5"
    trace+="$what|"
    if [ "$rc" -eq 2 ] && [ "$before" = "$after" ]; then
        pass=$((pass + 1)); refused=$((refused + 1))
    elif [ "$rc" -eq 0 ] && [ "$same" = yes ]; then
        pass=$((pass + 1)); accepted=$((accepted + 1))
    else
        fail=$((fail + 1))
        echo "FAIL: $what: exit $rc, $([ "$before" = "$after" ] && echo "folder unchanged" || echo "FOLDER CHANGED"), result $([ "$same" = yes ] && echo equal || echo different)"
    fi
}

# ---------------------------------------------------------------- damage
# random_bytes N: N bytes from the seeded generator (the damage is the same on every run)
random_bytes() {
    local j v
    for ((j = 0; j < $1; j++)); do v=$((RANDOM % 256)); printf "\\$(printf '%03o' "$v")"; done
}
# Every random draw is made in this shell, never in a $(...) or <(...):
# bash reseeds $RANDOM in each subshell, and the cases would differ from
# run to run. The damage functions say what they did in $how.
# damage_bytes FILE: one of four kinds of byte damage, at a random place
damage_bytes() {
    local f="$1" size kind at len
    size=$(stat -c %s "$f")
    kind=$((RANDOM % 4)); at=$(( (RANDOM * 32768 + RANDOM) % size ))
    case $kind in
    0) truncate -s "$at" "$f"; how="truncated to $at bytes" ;;
    1) local b=$(( RANDOM % 255 + 1 )) old
       old=$(od -An -tu1 -j "$at" -N1 "$f" | tr -d ' ')
       printf "$(printf '\\%03o' $(( old ^ b )))" | dd of="$f" bs=1 seek="$at" conv=notrunc status=none
       how="byte $at xor $b" ;;
    2) len=$((RANDOM % 64 + 1)); random_bytes "$len" >>"$f"; how="$len bytes appended" ;;
    3) len=$((RANDOM % 256 + 1)); dd if=/dev/zero of="$f" bs=1 seek="$at" count="$len" conv=notrunc status=none
       how="$len bytes zeroed at $at" ;;
    esac
}
# damage_text FILE: what a strict INI reader must see (or what changes nothing)
damage_text() {
    local f="$1" n k line
    n=$(wc -l <"$f"); k=$((RANDOM % n + 1)); line=$(sed -n "${k}p" "$f")
    case $((RANDOM % 6)) in
    0) local at=$((RANDOM % $(stat -c %s "$f")))
       { head -c "$at" "$f"; printf '\0'; tail -c +$((at + 1)) "$f"; } >"$f.d" && mv "$f.d" "$f"; how="NUL at $at" ;;
    1) awk -v k="$k" '{ print } NR == k { print }' "$f" >"$f.d" && mv "$f.d" "$f"; how="line $k twice" ;;
    2) awk -v k="$k" 'NR == k { $0 = "   " $0 } { print }' "$f" >"$f.d" && mv "$f.d" "$f"; how="line $k indented" ;;
    3) awk -v k="$k" 'NR == k { s = $0 " ;"; while (length(s) < 230) s = s "x"; $0 = s } { print }' "$f" >"$f.d" &&
           mv "$f.d" "$f"; how="line $k made 230 long" ;;
    4) cat "$f" "$f" >"$f.d" && mv "$f.d" "$f"; how="the file twice" ;;
    5) local len=$((RANDOM % 32 + 1)); random_bytes "$len" >>"$f"; how="$len bytes of junk appended ($line)" ;;
    esac
}

# case_dir: a fresh copy of the inputs, named as the undamaged ones (so
# that results compare as text)
case_dir() { rm -rf case && cp -a base case && cd case; }

for i in $(seq 1 "$per_kind"); do # beds: inspect, and an impact run on them
    case_dir
    damage_bytes bed.h5; before=$(snapshot)
    out=$("$bin" inspect bed.h5 --json 2>/dev/null); rc=$?
    outcome "bed ($how): inspect" "$rc" "$before" "$(snapshot)" "$([ "$out" = "$ref_inspect" ] && echo yes)"
    cd ..
done
for i in $(seq 1 "$per_kind"); do # checkpoints: resumed, must give the uninterrupted series
    case_dir
    damage_bytes cut/checkpoint.h5; before=$(snapshot)
    "$bin" impact --bed bed.h5 "${R[@]}" "${C[@]}" --out cut --resume >/dev/null 2>&1; rc=$?
    after=$(snapshot)
    outcome "checkpoint ($how): resume" "$rc" "$before" "$after" "$(cmp -s cut/series.csv full/series.csv && echo yes)"
    cd ..
done
for i in $(seq 1 "$per_kind"); do # summaries: analysed, and the run reused
    case_dir
    damage_bytes done/summary.json; before=$(snapshot)
    out=$("$bin" analyze done 2>/dev/null); rc=$?
    outcome "summary ($how): analyze" "$rc" "$before" "$(snapshot)" "$([ "$out" = "$ref_analyze" ] && echo yes)"
    # a damaged summary is not a finished run, but the folder still holds a run: refused without --overwrite
    before=$(snapshot)
    "$bin" impact --bed bed.h5 "${R[@]}" --set impact.max_time=0.005 --out done >/dev/null 2>&1; rc=$?
    outcome "summary ($how): impact over it" "$rc" "$before" "$(snapshot)" no
    cd ..
done
for i in $(seq 1 "$per_kind"); do # plans
    case_dir
    damage_text plan.ini; before=$(snapshot)
    out=$(dry_run); rc=$?
    outcome "plan ($how): dry run" "$rc" "$before" "$(snapshot)" "$([ "$out" = "$ref_plan" ] && echo yes)"
    cd ..
done
for i in $(seq 1 "$per_kind"); do # configurations
    case_dir
    damage_text good.ini; before=$(snapshot)
    out=$("$bin" config --config good.ini --json 2>/dev/null); rc=$?
    outcome "configuration ($how): config" "$rc" "$before" "$(snapshot)" "$([ "$out" = "$ref_config" ] && echo yes)"
    cd ..
done

# ---------------------------------------------------------------- arguments
# Each case is a good command line with one thing made bad: a value
# replaced by one bad for that option, a required option dropped, or an
# unknown option added; half of them with --json, whose stdout must then
# be one JSON error object.
pick() { local a=("$@"); PICK=${a[$((RANDOM % ${#a[@]}))]}; } # in $PICK
POSITIVE=("" abc nan inf -inf -1 0 -0 1e999 1,5 -- 1e . "1 2")
SPEED=("" abc nan inf -1 1e999 1,5 1e . 2000)
COUNT=("" abc 2.5 -5 1e3 99999999999999999999 " ")
BED_IN=(missing.h5 fifo dev folder plan.ini afile "")
FILE_OUT=(fifo dev folder link.h5 /proc/x missing/x "" afile/x)
RUN_OUT=(done cut afile /proc/x missing/x "")
SETS=(contact.gamma=abc bed.seed=-1 nope.x=1 contact = contact.gamma= bed.grains=2.5 bed.seed=18446744073709551616
      integration.dt=0 material.grain_diameter=0.002 mass.model=lead)
FOLDER_OUT=(fifo dev link.h5 /proc/x missing/x "" afile afile/x done) # not 'folder': fit takes an empty one
bad_case() { # fills the global args
    local cmd=$((RANDOM % 13)) slot
    case $cmd in
    0) args=(prepare --grains 20 --width 0.01 --out new.h5 --threads 1 --quiet)
       case $((RANDOM % 4)) in
       0) pick "${COUNT[@]}"; args[2]=$PICK ;; 1) pick "${POSITIVE[@]}"; args[4]=$PICK ;;
       2) pick "${FILE_OUT[@]}"; args[6]=$PICK ;; 3) args=("${args[@]:0:5}" "${args[@]:7}") ;; esac ;;
    1) args=(impact --bed bed.h5 --d 0.003 --rho-ratio 1 --vi 0.5 --out new_run --threads 1 --quiet)
       case $((RANDOM % 7)) in
       0) pick "${BED_IN[@]}"; args[2]=$PICK ;; 1) pick "${POSITIVE[@]}"; args[4]=$PICK ;; 2) pick "${POSITIVE[@]}"; args[6]=$PICK ;;
       3) pick "${SPEED[@]}"; args[8]=$PICK ;; 4) pick "${RUN_OUT[@]}"; args[10]=$PICK ;;
       5) pick "${SETS[@]}"; args+=(--set "$PICK") ;; 6) slot=$(( (RANDOM % 4) * 2 + 1 )); args=("${args[@]:0:$slot}" "${args[@]:$((slot + 2))}") ;; esac ;;
    2) args=(collide --vn 1)
       case $((RANDOM % 2)) in 0) pick "${POSITIVE[@]}" 1e6; args[2]=$PICK ;; 1) args=(collide) ;; esac ;;
    3) pick "${SETS[@]:0:9}" "${SETS[@]:10}"; args=(config --set "$PICK") ;; # not the valid grain_diameter
    4) pick "${BED_IN[@]}"; args=(inspect "$PICK") ;;
    5) args=(export bed.h5 --lammps new.data)
       case $((RANDOM % 3)) in 0) pick "${BED_IN[@]}"; args[1]=$PICK ;; 1) pick "${FILE_OUT[@]}" bed.h5 ./bed.h5; args[3]=$PICK ;;
       2) args=(export bed.h5) ;; esac ;;
    6) args=(render bed.h5 --png new.png)
       case $((RANDOM % 3)) in 0) pick "${BED_IN[@]}"; args[1]=$PICK ;; 1) pick "${FILE_OUT[@]}" bed.h5; args[3]=$PICK ;;
       2) pick "${COUNT[@]}" 15 16385; args+=(--width-px "$PICK") ;; esac ;;
    7) args=(sweep plan.ini --out new_sweep --quiet)
       case $((RANDOM % 2)) in 0) pick fifo dev folder missing.ini bed.h5; args[1]=$PICK ;;
       1) pick afile /proc/x missing/x ""; args[3]=$PICK ;; esac ;;
    8) args=(analyze done)
       case $((RANDOM % 2)) in 0) pick missing folder afile fifo; args[1]=$PICK ;; 1) args+=(--figures --out afile) ;; esac ;;
    9) args=(import --lammps bed.data --out new.h5 --quiet)
       case $((RANDOM % 4)) in 0) pick "${BED_IN[@]}" bed.h5; args[2]=$PICK ;; 1) pick "${FILE_OUT[@]}" bed.data ./bed.data; args[4]=$PICK ;;
       2) args=(import --lammps bed.data --quiet) ;; 3) pick "${SETS[@]}"; args+=(--set "$PICK") ;; esac ;;
    10) args=(fit traj.csv --d 0.02 --mass 0.01 --bootstrap 0 --quiet)
       case $((RANDOM % 6)) in 0) pick "${BED_IN[@]}" bed.h5 bed.data; args[1]=$PICK ;; 1) pick "${POSITIVE[@]}"; args[3]=$PICK ;;
       2) pick "${POSITIVE[@]}"; args[5]=$PICK ;; 3) pick "${FOLDER_OUT[@]}"; args+=(--out "$PICK") ;;
       4) pick "${COUNT[@]}" 100001; args[7]=$PICK ;; 5) args=(fit traj.csv --d 0.02 --bootstrap 0) ;; esac ;;
    11) args=(plan --d 0.01 --rho-ratio 1 --vi 1)
       case $((RANDOM % 5)) in 0) pick "${POSITIVE[@]}" 20; args[2]=$PICK ;; 1) pick "${POSITIVE[@]}" 2e4; args[4]=$PICK ;;
       2) pick "${SPEED[@]}"; args[6]=$PICK ;; 3) slot=$(( (RANDOM % 3) * 2 + 1 )); args=("${args[@]:0:$slot}" "${args[@]:$((slot + 2))}") ;;
       4) pick "${SETS[@]:0:9}" "${SETS[@]:10}"; args+=(--set "$PICK") ;; esac ;;
    12) args=(movie snaps --out new.mp4 --width-px 64 --quiet)
       case $((RANDOM % 5)) in 0) pick missing folder afile fifo done ""; args[1]=$PICK ;;
       1) pick "${FILE_OUT[@]}" snaps/frames/frames.idmf snaps/frames/../frames/frames.idmf; args[3]=$PICK ;;
       2) pick "${COUNT[@]}" 15 4097 321; args[5]=$PICK ;; 3) pick "${POSITIVE[@]}" 241; args+=(--fps "$PICK") ;;
       4) pick red "" 1:0 fast 1: :1; args+=(--color-range "$PICK") ;; esac ;;
    esac
    if [ $((RANDOM % 3)) -eq 0 ]; then pick --frobnicate -x --json=1 --threads; args+=("$PICK"); fi
}
n_args=$((8 * per_kind))
cd base || exit 1
for i in $(seq 1 "$n_args"); do
    bad_case
    json=$((RANDOM % 2))
    [ "$json" -eq 1 ] && args+=(--json)
    trace+="$(printf '%s ' "${args[@]}")|"
    before=$(snapshot)
    out=$("$bin" "${args[@]}" 2>/dev/null); rc=$?
    after=$(snapshot)
    if [ "$rc" -eq 2 ] && [ "$before" = "$after" ] &&
        { [ "$json" -eq 0 ] || grep -qE '^\{"error":".*","exit":2\}$' <<<"$out"; }; then
        pass=$((pass + 1)); refused=$((refused + 1))
    else
        fail=$((fail + 1))
        echo "FAIL: impactdem $(printf "'%s' " "${args[@]}"): exit $rc, $([ "$before" = "$after" ] && echo "folder unchanged" || echo "FOLDER CHANGED"), stdout: ${out:0:200}"
    fi
done
cd ..

[ -n "${TRACE_FILE:-}" ] && echo "$trace" | tr "|" "\n" >"$TRACE_FILE"
echo "property_refusals: $((pass + fail)) random bad inputs (seed ${2:-28}): $pass passed ($refused refused, $accepted accepted with the undamaged result), $fail failed"
[ "$fail" -eq 0 ]
