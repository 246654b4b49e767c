#!/usr/bin/env bash
# `movie` and `import` at the command line: a run's movie made as it goes
# and afterwards, export -> import -> export giving the same data file, and
# refusals that exit 2, name what is wrong and write nothing.
set -u
bin="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
pass=0 fail=0
expect() {
    local what="$1"
    shift
    if "$@"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: $what"; fi
}
listing() { find . -mindepth 1 | LC_ALL=C sort | tr '\n' ' '; }
# refused: exit 2, the message has $2, no file appears or changes
refused() {
    local what="$1" says="$2"
    shift 2
    local before after rc
    before=$(listing; cat run/movie.mp4 b.h5 2>/dev/null | md5sum)
    "$bin" "$@" >/dev/null 2>err.txt
    rc=$?
    after=$(listing; cat run/movie.mp4 b.h5 2>/dev/null | md5sum)
    expect "$what: exit 2 (got $rc)" test "$rc" -eq 2
    expect "$what: says '$says' (said: $(head -c 300 err.txt))" grep -qF -- "$says" err.txt
    expect "$what: nothing written" test "$before" = "$after"
}

touch err.txt
"$bin" prepare --grains 120 --width 0.016 --out bed.h5 --threads 1 --quiet >/dev/null || { echo "FAIL: prepare"; exit 1; }

# import: the round trip
"$bin" export bed.h5 --lammps a.data --quiet
"$bin" import --lammps a.data --out b.h5 >out.txt
expect "import exits 0" test $? -eq 0
expect "import names the provenance" grep -q "imported from LAMMPS data file 'a.data'" out.txt
"$bin" export b.h5 --lammps b.data --quiet
expect "export, import, export: the same data file" cmp -s a.data b.data
sed '12s/ 0$/ 0.5/' a.data >z.data # line 12: atom 1
refused "import, z != 0" "z.data:12: atom 1: z = 0.5" import --lammps z.data --out b.h5
refused "import, z != 0, new file" "z.data:12:" import --lammps z.data --out c.h5
refused "import, no input" "missing.data" import --lammps missing.data --out c.h5
refused "import, --out in a missing folder" "--out" import --lammps a.data --out nowhere/c.h5
refused "import, no --out" "--out BED.h5 are required" import --lammps a.data
refused "import, other mass model" "--set mass.model=slab" import --lammps a.data --out c.h5 --set mass.model=sphere
"$bin" import --lammps a.data --out c.h5 --set mass.model=sphere --ignore-density --quiet
expect "import --ignore-density takes the model's masses" test -s c.h5

# a run's movie, as it goes and afterwards
"$bin" impact --bed bed.h5 --d 0.003 --rho-ratio 1 --vi 0.4 --out run --threads 1 --quiet --movie --width-px 320 \
    --set impact.max_time=0.004 --set impact.stop_hold=0.002 >out.txt 2>&1
expect "impact --movie exits 0" test $? -eq 0
expect "impact --movie: movie.mp4" test -s run/movie.mp4
expect "impact --movie: frames.idmf" test -s run/frames/frames.idmf
expect "impact --movie: no PNG frames unless asked" test -z "$(ls run/frames | grep png)"
expect "impact --movie: the output names the movie" grep -q "movie: run/movie.mp4: .* frames, 320 x" out.txt
frames=$(grep -oE 'frames: [0-9]+ in' out.txt | grep -oE '[0-9]+')
"$bin" movie run --color pressure --width-px 320 --fps 10 --json >m.json
expect "movie exits 0" test $? -eq 0
expect "movie --color pressure: movie_pressure.mp4" test -s run/movie_pressure.mp4
expect "movie: every frame of the run ($frames)" grep -qE "\"frames\":[[:space:]]+$frames," m.json
expect "movie: width 320" grep -qE '"width":[[:space:]]+320,' m.json
"$bin" movie run --color-range scan --out scanned.mp4 >out.txt
expect "movie --color-range scan" grep -q "colour: speed from 0 to" out.txt
refused "movie, odd width" "--width-px 321: must be even" movie run --width-px 321
refused "movie, empty range" "HI must be larger than LO" movie run --color-range 1:0
refused "movie, bad range" "must be LO:HI" movie run --color-range fast
refused "movie, bad fps" "--fps 0: must be 1 to 240" movie run --fps 0
refused "movie, bad colour" "must be speed, pressure, id or spin" movie run --color red
refused "movie by spin of a frictionless run" "holds no spins" movie run --color spin --out spin.mp4
refused "impact --color spin without friction" "--color spin: without friction" impact --bed bed.h5 --d 0.003 \
    --rho-ratio 1 --vi 0.4 --out run3 --movie --color spin
refused "movie, no run" "has no frames/frames.idmf" movie nowhere
refused "movie, a run without frames" "has no frames/frames.idmf" movie .
refused "movie, --out in a missing folder" "--out" movie run --out nowhere/m.mp4
refused "movie, --set" "--config and --set do not apply" movie run --set contact.gamma=1
refused "impact, scan before the run" "--color-range scan needs the finished run" impact --bed bed.h5 --d 0.003 \
    --rho-ratio 1 --vi 0.4 --out run2 --movie --color-range scan
# a frictional run: its frames hold the spins, its dump omegaz, its movie by spin
"$bin" impact --bed bed.h5 --d 0.003 --rho-ratio 1 --vi 0.4 --out spun --threads 1 --quiet --movie --color spin \
    --width-px 320 --dump --set friction.mu=0.3 --set impact.max_time=0.004 --set impact.stop_hold=0.002 \
    >out.txt 2>&1
expect "impact --movie --color spin with friction exits 0 ($(tail -1 out.txt))" test $? -eq 0
expect "... the movie" test -s spun/movie.mp4
expect "... the dump has omegaz" grep -q "ITEM: ATOMS id type x y z radius vx vy omegaz" spun/frames/dump.lammpstrj
expect "... each atom its nine columns" \
    awk '/^ITEM: ATOMS/ { a = 1; next } /^ITEM/ { a = 0 } a && NF != 9 { bad = 1 } END { exit bad }' spun/frames/dump.lammpstrj
"$bin" movie spun --color spin --color-range scan --width-px 320 >out.txt
expect "movie --color spin --color-range scan" grep -qE "colour: spin from -[0-9.e+]+ to [0-9.e+]+ rad/s" out.txt
expect "... movie_spin.mp4" test -s spun/movie_spin.mp4
echo "movie_import_cli: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
