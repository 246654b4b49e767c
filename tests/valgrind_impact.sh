#!/usr/bin/env bash
# valgrind memcheck over the main commands, on tiny inputs.
#
#   bash tests/valgrind_impact.sh BUILD_DIR
#
# BUILD_DIR must be a build without -march=native (valgrind 3.19 cannot
# decode AVX-512): cmake -S . -B build-valgrind -DIDM_NATIVE=OFF
# -DCMAKE_BUILD_TYPE=RelWithDebInfo. Each command runs under
# `valgrind --error-exitcode=1 --leak-check=full
# --errors-for-leak-kinds=definite,indirect`; any memory error or definite
# or indirect leak fails the script. Writes only in a temporary folder.
# About 2 minutes (valgrind is ~50 times slower than a native run).
set -u
build="${1:?usage: valgrind_impact.sh BUILD_DIR}"
bin="$(cd "$build" && pwd)/impactdem"
[ -x "$bin" ] || { echo "valgrind_impact: no $bin (build the impactdem_cli target)"; exit 1; }
command -v valgrind >/dev/null || { echo "valgrind_impact: valgrind is not installed"; exit 1; }
if grep -q '^IDM_NATIVE:BOOL=ON' "$build/CMakeCache.txt" 2>/dev/null; then
    echo "valgrind_impact: $build is built with -march=native; configure it with -DIDM_NATIVE=OFF"
    exit 1
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
export OMP_NUM_THREADS=1
# a wait policy of our own, so that the program does not run itself again
# to set one (src/cli/main.c): valgrind does not follow that exec
export GOMP_SPINCOUNT="${GOMP_SPINCOUNT:-1000}"
pass=0 fail=0
run() { # name command...   (the command must exit 0; `want=2 run ...` for a refusal)
    local name="$1"; shift
    local expect="${want:-0}"
    local t0=$SECONDS
    valgrind --quiet --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,indirect \
        --show-leak-kinds=definite,indirect --track-origins=yes --num-callers=30 \
        --log-file="$tmp/$name.valgrind" "$bin" "$@" >"$tmp/$name.out" 2>&1
    local rc=$?
    local errors
    errors=$(grep -oE 'ERROR SUMMARY: [0-9]+ errors' "$tmp/$name.valgrind" | tail -1)
    if [ "$rc" -eq "$expect" ] && ! grep -qE 'definitely lost: [1-9]|indirectly lost: [1-9]' "$tmp/$name.valgrind"; then
        pass=$((pass + 1))
        echo "ok   $name ($((SECONDS - t0)) s): ${errors:-no errors}, no definite or indirect leak"
    else
        fail=$((fail + 1))
        echo "FAIL $name (exit $rc): impactdem $*"
        sed -n 1,80p "$tmp/$name.valgrind"
        tail -5 "$tmp/$name.out"
    fi
}
run prepare prepare --grains 150 --width 0.02 --out bed.h5 --threads 1 --quiet
if [ ! -s bed.h5 ]; then
    echo "FAIL: prepare wrote no bed; the other commands need it"
    exit 1
fi
run impact impact --bed bed.h5 --d 0.004 --rho-ratio 1 --vi 0.5 --set impact.max_time=0.003 --set impact.stop_hold=0.001 \
    --threads 1 --out run --quiet --snapshot-every 0.001 --dump
[ -s run/summary.json ] || { echo "FAIL: impact wrote no summary.json"; fail=$((fail + 1)); }
run inspect inspect bed.h5
run inspect_json inspect bed.h5 --json
run export export bed.h5 --lammps bed.data --vtk bed.vtp
run import import --lammps bed.data --out imported.h5
# not `movie`: libavcodec's dependency libhwy (libjxl) runs RDTSCP when it is
# loaded, which valgrind 3.19 cannot execute (SIGILL inside libhwy's init)
run render render bed.h5 --png bed.png --color pressure --width-px 300
run collide collide --vn 0.5 --threads 1
run config config --set contact.gamma=0.05
want=2 run refused_bed inspect run/series.csv   # an error path: exits 2, still clean
echo "valgrind_impact: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
