#!/usr/bin/env bash
# Command-line refusals: every bad argument, configuration or output path
# of prepare, impact, collide, config, inspect, export, render, sweep,
# analyze and fit exits 2 with a message naming the option or file and what is
# wrong, and changes nothing: every file that existed is byte for byte the
# same after (sha256 of each), and nothing new is left (the list of names
# and their types). The destructive cases of issue 28 run against a
# character device (mknod c 1 3, made in this test's own temporary folder,
# never a real /dev path), a FIFO and a symbolic link made here, a finished
# run and an interrupted one. Counts the inputs tried.
#
#   bash tests/cli_refusals.sh IMPACTDEM_BINARY
set -u
bin="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
pass=0 fail=0 bad=0 # bad: the bad inputs tried (check, check_json); the rest are checks of good runs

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

# The folder's state: every name with its type, and the sha256 of every
# regular file (a FIFO or a device is never read).
snapshot() {
    find . -mindepth 1 -printf '%y %p\n' | LC_ALL=C sort
    find . -type f -print0 | LC_ALL=C sort -z | xargs -0 -r sha256sum
}
check() { # expected-message command...
    local want="$1"; shift
    bad=$((bad + 1))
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
        [ "$before" = "$after" ] || echo "      and it changed: $(diff <(echo "$before") <(echo "$after") | grep '^[<>]' | tr '\n' ' ')"
    fi
}
# check_json expected-message command...: as check, and stdout is the one
# JSON object {"error": "...", "exit": 2}
check_json() {
    local want="$1"; shift
    bad=$((bad + 1))
    local out rc
    out=$("$@" 2>/dev/null); rc=$?
    if [ "$rc" -eq 2 ] && [ "$(wc -l <<<"$out")" -eq 1 ] && grep -qE '^\{"error":".*","exit":2\}$' <<<"$out" &&
        grep -qF -- "$want" <<<"$out"; then
        pass=$((pass + 1))
    else
        fail=$((fail + 1))
        echo "FAIL: '$*' exited $rc, stdout: $out (wanted one JSON error object with exit 2 and '$want')"
    fi
}

P=(prepare --grains 20 --width 0.01 --threads 1 --quiet)
I=(impact --bed bed.h5 --d 0.003 --rho-ratio 1 --vi 0.5 --threads 1 --quiet)
# the same without one of the experiment's options (an option given twice is refused)
I_d=(impact --bed bed.h5 --rho-ratio 1 --vi 0.5 --threads 1 --quiet)
I_vi=(impact --bed bed.h5 --d 0.003 --rho-ratio 1 --threads 1 --quiet)
I_rho=(impact --bed bed.h5 --d 0.003 --vi 0.5 --threads 1 --quiet)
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
# a box 30 m square holds 9.4e8 grains of 1 mm; 0.1 mm x 1 mm none
check "holds 938595335 grains at phi = 0.83: it must be 1 to 1e8" "$bin" prepare --width 30 --height 30 --out new.h5
check "holds 0 grains at phi = 0.83: it must be 1 to 1e8" "$bin" prepare --width 0.001 --height 0.0001 --out new.h5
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
check "--d 'abc' is not a finite number" "$bin" "${I_d[@]}" --out run --d abc
check "--d must be > 0 (m)" "$bin" "${I_d[@]}" --out run --d -0.003
check "--d must be > 0 (m)" "$bin" "${I_d[@]}" --out run --d 0
check "--vi 'nan' is not a finite number" "$bin" "${I_vi[@]}" --out run --vi nan
check "--vi -1 must be >= 0 (m/s)" "$bin" "${I_vi[@]}" --out run --vi -1
check "--rho-ratio must be > 0" "$bin" "${I_rho[@]}" --out run --rho-ratio 0
check "--rho-ratio '1,5' is not a finite number" "$bin" "${I_rho[@]}" --out run --rho-ratio 1,5
check "impact.x0 = 2 is out of range" "$bin" "${I[@]}" --out run --x0 2
check "impact.x0 = 2 is out of range" "$bin" "${I[@]}" --out run --config range.ini
check "impact.snapshot_interval = -1 is out of range" "$bin" "${I[@]}" --out run --snapshot-every -1
check "projectile diameter 0.02 m is not smaller than the bed width" "$bin" "${I_d[@]}" --out run --d 0.02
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

# ---------------------------------------------------------------- issue 28
# Things that are not regular files, made here: a character device (the
# numbers of /dev/null: harmless if written), a FIFO, a symbolic link.
mknod dev c 1 3 || { echo "cli_refusals: cannot mknod (not root?)"; exit 1; }
mkfifo fifo
ln -s bed.h5 link.h5
mkdir folder
"$bin" prepare --grains 20 --width 0.01 --seed 7 --out bed7.h5 --threads 1 --quiet >/dev/null 2>&1 ||
    { echo "cli_refusals: cannot prepare the second bed"; exit 1; }
ln bed.h5 hard.h5
R=(--d 0.003 --rho-ratio 1 --vi 0.5 --threads 1 --quiet)
# a finished run, and an interrupted one (SIGTERM once its first checkpoint is there)
"$bin" impact --bed bed.h5 "${R[@]}" --set impact.max_time=0.005 --out done >/dev/null 2>&1 ||
    { echo "cli_refusals: cannot make the finished run"; exit 1; }
"$bin" impact --bed bed.h5 "${R[@]}" --set impact.max_time=0.3 --set impact.stop_speed=1e-9 \
    --set impact.checkpoint_minutes=0.0002 --out cut >/dev/null 2>&1 &
pid=$!
for _ in $(seq 1 500); do [ -f cut/checkpoint.h5 ] && break; sleep 0.01; done
kill -TERM "$pid"; wait "$pid"
[ -f cut/checkpoint.h5 ] && [ ! -e cut/summary.json ] || { echo "cli_refusals: cannot make the interrupted run"; exit 1; }
C=(--set impact.max_time=0.3 --set impact.stop_speed=1e-9 --set impact.checkpoint_minutes=0.0002)
printf '[sweep]\nd = 0.003\nrho_ratio = 1\nvi = 0.5\n' >plan.ini
printf '[contact]\ngamma = 0.05\n  0.07\n' >continued.ini
printf '[contact]\ngamma = 0.05\ngamma = 0.07\n' >twice.ini
printf '[contact]\ngamma = 0.05\n[contact]\nk = 0\n' >sections.ini
printf '[contact]\ngamma = 0.05\0junk\n' >nul.ini
mkdir -p garbage/r1 garbage/r2 && echo '{"delta":' >garbage/r1/summary.json && echo nonsense >garbage/r2/summary.json
mkdir -p runs_copy && cp -r done runs_copy/ && echo "not a run" >taken

# 1. outputs over things that are not regular files, and outputs that are inputs
check "--lammps 'dev' exists and is a character device" "$bin" export bed.h5 --lammps dev
check "--lammps 'fifo' exists and is a FIFO" "$bin" export bed.h5 --lammps fifo
check "--vtk 'dev' exists and is a character device" "$bin" export bed.h5 --vtk dev
check "--lammps 'link.h5' exists and is a symbolic link" "$bin" export bed.h5 --lammps link.h5
check "--png 'dev' exists and is a character device" "$bin" render bed.h5 --png dev
check "--png 'fifo' exists and is a FIFO" "$bin" render bed.h5 --png fifo
check "--out 'dev' exists and is a character device" "$bin" "${P[@]}" --out dev
check "--out 'fifo' exists and is a FIFO" "$bin" "${P[@]}" --out fifo
check "--checkpoint 'fifo' exists and is a FIFO" "$bin" "${P[@]}" --out new.h5 --checkpoint fifo
check "--lammps 'bed.h5' is the same file as the bed file 'bed.h5'" "$bin" export bed.h5 --lammps bed.h5
check "--lammps './bed.h5' is the same file as the bed file 'bed.h5'" "$bin" export bed.h5 --lammps ./bed.h5
check "--lammps 'hard.h5' is the same file as the bed file 'bed.h5'" "$bin" export bed.h5 --lammps hard.h5
check "--vtk '../$(basename "$tmp")/bed.h5' is the same file as the bed file" "$bin" export bed.h5 --vtk "../$(basename "$tmp")/bed.h5"
check "--png 'bed.h5' is the same file as the bed file 'bed.h5'" "$bin" render bed.h5 --png bed.h5
check "--out 'same.h5' is the same file as --checkpoint 'same.h5'" "$bin" "${P[@]}" --out same.h5 --checkpoint same.h5
printf '[contact]\ngamma = 0.065\n' >good.ini
check "--out 'good.ini' is the same file as --config 'good.ini'" "$bin" "${P[@]}" --out good.ini --config good.ini
# 1. a run folder in use is refused before anything is touched
check "--out 'done' holds a finished run (summary.json): it is kept" "$bin" impact --bed bed.h5 "${R[@]}" --out done
check "impact.x0 = 0.01 puts the projectile" "$bin" impact --bed bed.h5 "${R[@]}" --out done --x0 0.01
check "impact.x0 = 0.01 puts the projectile" "$bin" impact --bed bed.h5 "${R[@]}" --out cut --x0 0.01
check "--out 'cut' holds an interrupted run (checkpoint.h5): it is kept; give --resume" "$bin" impact --bed bed.h5 "${R[@]}" "${C[@]}" --out cut
check "--resume and --overwrite exclude each other" "$bin" impact --bed bed.h5 "${R[@]}" --out cut --resume --overwrite
check "--out 'taken': exists and is not a folder" "$bin" impact --bed bed.h5 "${R[@]}" --out taken
# 2. a resume must be the run it resumes
check "impact.diameter = 0.003 in the file, 0.004 here" "$bin" impact --bed bed.h5 --rho-ratio 1 --vi 0.5 --threads 1 --quiet "${C[@]}" --out cut --resume --d 0.004
check "impact.density_ratio = 1 in the file, 2 here; impact.impact_speed = 0.5 in the file, 1 here" \
    "$bin" impact --bed bed.h5 --d 0.003 --threads 1 --quiet "${C[@]}" --out cut --resume --rho-ratio 2 --vi 1
check "bed.content = fnv1a64:" "$bin" impact --bed bed7.h5 "${R[@]}" "${C[@]}" --out cut --resume
check "impact.max_time = 0.3 in the file, 0.2 here" "$bin" impact --bed bed.h5 "${R[@]}" "${C[@]}" --set impact.max_time=0.2 --out cut --resume
# 2. overrides that contradict the bed
check "material.grain_diameter = 0.001 in the bed, 0.002 here" "$bin" impact --bed bed.h5 "${R[@]}" --out new_run --set material.grain_diameter=0.002
check "mass.model = slab in the bed, sphere here" "$bin" impact --bed bed.h5 "${R[@]}" --out new_run --set mass.model=sphere
check "integration.gravity = 9.8 in the bed, 5 here" "$bin" impact --bed bed.h5 "${R[@]}" --out new_run --set integration.gravity=5
check "material.effective_modulus = 69000000000 in the bed, 1000000000 here" "$bin" impact --bed bed.h5 "${R[@]}" --out new_run --set material.effective_modulus=1e9
check "bed.seed = 1 in the bed, 7 here" "$bin" impact --bed bed.h5 "${R[@]}" --out new_run --set bed.seed=7
# 2. integers as integers, configuration files strictly
check "bed.seed = 18446744073709551616 is out of range" "$bin" config --set bed.seed=18446744073709551616
check "bed.seed = -1 is out of range" "$bin" config --set bed.seed=-1
check "bed.seed = '1e3' must be an integer" "$bin" config --set bed.seed=1e3
check "bed.grains = '0x10' must be an integer" "$bin" config --set bed.grains=0x10
check "continued.ini:3: indented line after 'gamma' (line 2)" "$bin" config --config continued.ini
check "twice.ini:3: 'gamma' is given twice in [contact] (first at line 2)" "$bin" config --config twice.ini
check "sections.ini:3: section [contact] is given twice (first at line 1)" "$bin" config --config sections.ini
check "nul.ini:2: a NUL byte at column 13" "$bin" config --config nul.ini
# 3. inputs that are not regular files
check "configuration file 'fifo' is a FIFO, not a regular file" "$bin" config --config fifo
check "configuration file 'folder' is a folder, not a regular file" "$bin" config --config folder
check "configuration file 'dev' is a character device" "$bin" config --config dev
check "plan 'fifo' is a FIFO, not a regular file" "$bin" sweep fifo --dry-run
check "plan 'folder' is a folder, not a regular file" "$bin" sweep folder --dry-run
check "bed file 'fifo': it is a FIFO, not a regular file" "$bin" inspect fifo
check "bed file 'dev': it is a character device, not a regular file" "$bin" impact --bed dev "${R[@]}" --out new_run
# 4. exit codes: 2 for every bad argument
check "--out 'afile': exists and is not a folder" "$bin" sweep plan.ini --out afile --quiet
check "--out 'nope/sub': no folder 'nope'" "$bin" sweep plan.ini --out nope/sub --quiet
check "--out '/proc/x': cannot create files in folder '/proc'" "$bin" sweep plan.ini --out /proc/x --quiet
check "--resume: no checkpoint.h5 in 'folder': nothing to resume" "$bin" impact --bed bed.h5 "${R[@]}" --out folder --resume
check "--resume: no checkpoint.h5 in 'new_run'" "$bin" impact --bed bed.h5 "${R[@]}" --out new_run --resume
check "--resume: 'done' holds a finished run (summary.json): nothing to resume" "$bin" impact --bed bed.h5 "${R[@]}" --out done --resume
mkdir -p ckdir/checkpoint.h5
check "run folder 'ckdir': 'ckdir/checkpoint.h5' is a folder, not a regular file" "$bin" impact --bed bed.h5 "${R[@]}" --out ckdir --resume
mkdir -p noseries && cp cut/checkpoint.h5 noseries/
check "cannot open series 'noseries/series.csv'" "$bin" impact --bed bed.h5 "${R[@]}" "${C[@]}" --out noseries --resume
check "--out 'afile': exists and is not a folder" "$bin" analyze runs_copy --figures --out afile
check "--vn 1e+06 m/s cannot be integrated with these parameters" "$bin" collide --vn 1e6
check "--d (impact.diameter) and --rho-ratio or --density (impact.density_ratio) are required" "$bin" impact --bed bed.h5 --vi 1 --out new_run
check "--rho-ratio or --density (impact.density_ratio) and --vi or --drop-height (impact.impact_speed) are required" "$bin" impact --bed bed.h5 --set impact.diameter=0.003 --out new_run
check "it must exceed 4 d_max = 0.0048 m" "$bin" prepare --grains 5 --width 0.0013 --out w.h5
check "no run to analyse under 'garbage': 2 summaries refused" "$bin" analyze garbage
check_json "cannot open bed file 'missing.h5'" "$bin" impact --json --bed missing.h5 "${R[@]}" --out new_run
check_json "--width 'x' is not a finite number" "$bin" prepare --width x --grains 20 --out n.h5 --json
check_json "unknown option or missing value: '--nope'" "$bin" config --json --nope
check_json "holds a finished run" "$bin" impact --bed bed.h5 "${R[@]}" --out done --json

# the commands main brought: import, movie, fit, plan, analyze --paper-protocol, impact --movie
"$bin" export bed.h5 --lammps bed.data --quiet || { echo "cli_refusals: cannot export the test bed"; exit 1; }
ln bed.data hard.data
"$bin" impact --bed bed.h5 "${R[@]}" --set impact.max_time=0.004 --snapshot-every 0.001 --out snaps >/dev/null 2>&1 &&
    [ -s snaps/frames/frames.idmf ] || { echo "cli_refusals: cannot make the run with frames"; exit 1; }
mkdir -p fifoframes/frames && mkfifo fifoframes/frames/frames.idmf
mkdir -p oldmovie && echo "an earlier movie" >oldmovie/movie.mp4
head -c 3000 /dev/urandom >noise.csv
check "--out 'dev' exists and is a character device" "$bin" import --lammps bed.data --out dev
check "--out 'fifo' exists and is a FIFO" "$bin" import --lammps bed.data --out fifo
check "--out 'link.h5' exists and is a symbolic link" "$bin" import --lammps bed.data --out link.h5
check "--out 'hard.data' is the same file as --lammps 'bed.data'" "$bin" import --lammps bed.data --out hard.data
check "--out './bed.data' is the same file as --lammps 'bed.data'" "$bin" import --lammps bed.data --out ./bed.data
check "--out 'good.ini' is the same file as --config 'good.ini'" "$bin" import --lammps bed.data --out good.ini --config good.ini
check "LAMMPS data file 'fifo' is a FIFO, not a regular file" "$bin" import --lammps fifo --out new.h5
check "LAMMPS data file 'folder' is a folder, not a regular file" "$bin" import --lammps folder --out new.h5
check "LAMMPS data file 'dev' is a character device" "$bin" import --lammps dev --out new.h5
check "unknown option or missing value: '--nope'" "$bin" import --lammps bed.data --out new.h5 --nope
check_json "LAMMPS data file 'fifo' is a FIFO" "$bin" import --lammps fifo --out new.h5 --json
check "--out 'dev' exists and is a character device" "$bin" movie snaps --out dev
check "--out 'fifo' exists and is a FIFO" "$bin" movie snaps --out fifo
check "--out 'snaps/frames/frames.idmf' is the same file as the frames file" "$bin" movie snaps --out snaps/frames/frames.idmf
check "is the same file as the frames file" "$bin" movie snaps --out snaps/frames/../frames/frames.idmf
check "frames file 'fifoframes/frames/frames.idmf' is a FIFO, not a regular file" "$bin" movie fifoframes
check "--crf 0: must be 1 to 51" "$bin" movie snaps --crf 0
check "--crf '2x' is not an integer" "$bin" movie snaps --crf 2x
check_json "--fps 0: must be 1 to 240" "$bin" movie snaps --fps 0 --json
check "--out 'done' holds a finished run (summary.json): it is kept" "$bin" impact --bed bed.h5 "${R[@]}" --out done --movie
check "--out 'oldmovie' holds the start of a run (movie.mp4" "$bin" impact --bed bed.h5 "${R[@]}" --out oldmovie --movie
check "--out 'snaps' holds a finished run" "$bin" impact --bed bed.h5 "${R[@]}" --out snaps --snapshot-every 0.002
check "trajectory file 'fifo' is a FIFO, not a regular file" "$bin" fit fifo --d 0.02 --mass 0.01
check "trajectory file 'folder' is a folder, not a regular file" "$bin" fit folder --d 0.02 --mass 0.01
check "trajectory file 'dev' is a character device" "$bin" fit dev --d 0.02 --mass 0.01
check "noise.csv:" "$bin" fit noise.csv --d 0.02 --mass 0.01
check "bed file 'fifo': it is a FIFO, not a regular file" "$bin" fit series.csv --d 0.02 --mass 0.01 --rho-ratio 1 --simulate --out fitrun --bed fifo
check "bed file 'dev': it is a character device" "$bin" fit series.csv --d 0.02 --mass 0.01 --rho-ratio 1 --simulate --out fitrun --bed dev
check "--bed 'nope/b.h5': no folder 'nope'" "$bin" fit series.csv --d 0.02 --mass 0.01 --rho-ratio 1 --simulate --out fitrun --bed nope/b.h5
check "--out 'dev': exists and is not a folder" "$bin" fit series.csv --d 0.02 --mass 0.01 --out dev
check "--out 'done': exists and is not an empty folder" "$bin" fit series.csv --d 0.02 --mass 0.01 --out done
check "--seed -1: must be >= 0" "$bin" fit series.csv --d 0.02 --mass 0.01 --seed -1
check "configuration file 'fifo' is a FIFO" "$bin" fit series.csv --d 0.02 --mass 0.01 --config fifo
check_json "trajectory file 'fifo' is a FIFO" "$bin" fit fifo --d 0.02 --mass 0.01 --json
check "impact.diameter = 20 is out of range" "$bin" plan --d 20 --rho-ratio 1 --vi 1
check "impact.density_ratio = 20000 is out of range" "$bin" plan --d 0.01 --rho-ratio 2e4 --vi 1
check "impact.impact_speed = 5000 is out of range" "$bin" plan --d 0.01 --rho-ratio 1 --vi 5000
check "configuration file 'fifo' is a FIFO" "$bin" plan --d 0.01 --rho-ratio 1 --vi 1 --config fifo
check "unexpected argument 'extra'" "$bin" plan --d 0.01 --rho-ratio 1 --vi 1 extra
check_json "unknown option or missing value: '--nope'" "$bin" plan --nope --json
check_json "--d (the projectile's diameter, m) is required" "$bin" plan --rho-ratio 1 --vi 1 --json
check "cannot open directory 'missing'" "$bin" analyze runs_copy --paper-protocol --extra missing
check "'afile'" "$bin" analyze runs_copy --paper-protocol --extra afile
check "--extra is only used with --paper-protocol" "$bin" analyze runs_copy --extra runs_copy
check "--out 'afile': exists and is not a folder" "$bin" analyze runs_copy --paper-protocol --figures --out afile

# accepted, not bad: --bed-differs runs another contact law on this packing and the summary says so
if "$bin" impact --bed bed.h5 "${R[@]}" --set impact.max_time=0.002 --set contact.gamma=0.1 --bed-differs \
        --out differs >/dev/null 2>&1 &&
    grep -q '"parameters_differ":[[:space:]]*"contact.gamma = 0.065 in the bed, 0.1 here"' differs/summary.json; then
    :
else
    echo "FAIL: --bed-differs: the run or its record of the difference"; fail=$((fail + 1))
fi

# accepted, the damage named: a time-reversed series.csv is not drawn (fig. 1
# would come out reversed), the run's sealed summary still counts
mkdir -p reversed && cp -r done reversed/ &&
    { head -1 done/series.csv; tail -n +2 done/series.csv | tac; } >reversed/done/series.csv
out=$("$bin" analyze reversed --figures --out reversed_figs --quiet 2>&1)
if grep -qF "series not used for done: reversed/done/series.csv:3:" <<<"$out" &&
    grep -qF "is not after the row before it" <<<"$out" && ! grep -q "^done," reversed_figs/fig1.csv 2>/dev/null; then
    pass=$((pass + 1))
else
    echo "FAIL: analyze on a time-reversed series: $out"; fail=$((fail + 1))
fi
# accepted, capped: workers and threads beyond the processors, with a warning each
procs=$(nproc)
printf '[sweep]\nd = 0.003\nrho_ratio = 1\nvi = 0.5\n[impact]\nmax_time = 0.002\n' >capped.ini
out=$("$bin" sweep capped.ini --out capped --workers $((procs * 4)) --threads 4 --quiet 2>&1); rc=$?
if [ "$rc" -eq 0 ] && grep -qF -- "--workers $((procs * 4)) is more than the $procs processor" <<<"$out" &&
    grep -qF "using 1 thread per run" <<<"$out"; then
    pass=$((pass + 1))
else
    echo "FAIL: sweep --workers $((procs * 4)) --threads 4 (exit $rc): $out"; fail=$((fail + 1))
fi

# fit: the trajectory file (each refusal naming FILE:LINE) and the options
# a trajectory: eq. (4.2) sampled by `impactdem model`, with a row before the contact
"$bin" model --d 0.02 --rho-ratio 1 --vi 1 --samples 120 |
    awk 'BEGIN { print "# eq. (4.2), d = 20 mm"; print "t,z,v"; print "-0.001,-0.000995,0.99" }
         $1 ~ /^[0-9.e-]+$/ && NF == 3 { print $1 "," $2 "," $3 }' >good.csv
[ "$(wc -l <good.csv)" -ge 100 ] || { echo "cli_refusals: cannot make the fit's test trajectory"; exit 1; }
fit=("$bin" fit good.csv --d 0.02 --mass 0.01)

check "missing.csv': No such file" "$bin" fit missing.csv --d 0.02 --mass 0.01
printf 't,x\n0,0\n' >nocol.csv
check "nocol.csv:1: the header has no column z" "$bin" fit nocol.csv --d 0.02 --mass 0.01
printf 't,z (mm)\n0,0\n' >mm.csv
check "mm.csv:1: column 'z (mm)' is in 'mm'" "$bin" fit mm.csv --d 0.02 --mass 0.01
sed '7s/,[^,]*,/,nan,/' good.csv >nan.csv
check "nan.csv:7: z = 'nan' is not a finite number" "$bin" fit nan.csv --d 0.02 --mass 0.01
awk 'NR == 9 { t = $0; getline; print; print t; next } { print }' good.csv >order.csv
check "order.csv:10: t = " "$bin" fit order.csv --d 0.02 --mass 0.01
check "times must increase" "$bin" fit order.csv --d 0.02 --mass 0.01
awk -F, 'NR > 2 { $2 = $2 * 1e6 } { print }' OFS=, good.csv >km.csv
check "km.csv:3: z = -995 m: a depth beyond 10 m" "$bin" fit km.csv --d 0.02 --mass 0.01
awk -F, 'NR > 2 { $2 = $2 * 1e2 } { print }' OFS=, good.csv >cm.csv
check "diameters deep (d = 0.02 m): are the depths (and d) in metres?" "$bin" fit cm.csv --d 0.02 --mass 0.01
awk -F, 'NR > 2 { $1 = $1 * 1e3 } { print }' OFS=, good.csv >ms.csv
check "are the times in seconds?" "$bin" fit ms.csv --d 0.02 --mass 0.01
head -8 good.csv >few.csv
check "few.csv: only 6 rows" "$bin" fit few.csv --d 0.02 --mass 0.01
printf 't,z\n0,-0.001\n0.001,-0.002\n' >above.csv
check "above.csv: the sphere never goes below the surface" "$bin" fit above.csv --d 0.02 --mass 0.01
printf 't,z\n0,0\n0.001,0.001,7\n' >fields.csv
check "fields.csv:3: 3 fields where the header has 2" "$bin" fit fields.csv --d 0.02 --mass 0.01
# the options
check "a trajectory file (FILE.csv) is required" "$bin" fit --d 0.02 --mass 0.01
check "--d (the projectile diameter, m) and --mass (kg) are required" "$bin" fit good.csv --d 0.02
check "--d 30: a projectile diameter beyond 1 m" "$bin" fit good.csv --d 30 --mass 0.01
check "--mass must be > 0 (kg)" "$bin" fit good.csv --d 0.02 --mass -1
check "--vi -1: the impact speed must be >= 0" "${fit[@]}" --vi -1
check "--bootstrap -3: between 0 and 100000 replicates" "${fit[@]}" --bootstrap -3
check "--simulate needs --out DIR" "${fit[@]}" --simulate --rho-ratio 1
check "--simulate needs --out DIR" "${fit[@]}" --simulate --out new
check "--bed applies to --simulate only" "${fit[@]}" --bed bed.h5
check "unexpected argument 'extra'" "${fit[@]}" extra
mkdir full && echo keep >full/keep
check "--out 'full': exists and is not an empty folder" "${fit[@]}" --out full
check "--out 'good.csv': exists and is not a folder" "${fit[@]}" --out good.csv
[ "$(cat full/keep)" = keep ] || { echo "FAIL: full/keep changed"; fail=$((fail + 1)); }


# the positive control: the same command on good input gives the JSON object of docs/fit.md
json=$("${fit[@]}" --rho-ratio 1 --json --bootstrap 50)
rc=$?
for key in '"k":' '"d_1":' '"v_i":' '"a_z":' '"a_v":' '"delta":' '"t_s":' '"rms":' '"points":' '"value":' \
    '"stderr":' '"stderr_bootstrap":' '"data":'; do
    if [ "$rc" -ne 0 ] || ! grep -qF -- "$key" <<<"$json"; then
        echo "FAIL: fit --json (exit $rc) lacks $key"; fail=$((fail + 1))
    else
        pass=$((pass + 1))
    fi
done
# with --out: the files, into a new folder and into an empty one
mkdir empty
for out in new empty; do
    if "${fit[@]}" --rho-ratio 1 --bootstrap 20 --out "$out" --quiet >/dev/null 2>"$out.err" &&
        [ -s "$out/fit.csv" ] && [ -s "$out/curve.csv" ] && [ -s "$out/fit.json" ] && [ -s "$out/fit.gp" ] &&
        [ "$(head -1 "$out/fit.csv")" = "t,z,z_fit,residual,in_window,v_fit,a_fit,v" ] &&
        ! ls "$out" | grep -q tmp; then
        pass=$((pass + 1))
    else
        echo "FAIL: fit --out $out: $(cat "$out.err"), files: $(ls "$out" 2>&1)"; fail=$((fail + 1))
    fi
    if command -v gnuplot >/dev/null; then
        if [ -s "$out/fit.png" ]; then pass=$((pass + 1)); else echo "FAIL: no $out/fit.png"; fail=$((fail + 1)); fi
    fi
done
[ "$(cksum bed.h5)" = "$cksum_before" ] || { echo "FAIL: the bed file was modified"; fail=$((fail + 1)); }
echo "cli_refusals: $bad bad inputs and $((pass + fail - bad)) checks of good runs: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
