#!/usr/bin/env bash
# Smoke run of `impactdem bench` at a tiny size (benchmarks are never timed
# tests): the bed is prepared and cached, --tile multiplies the grains, and
# the JSON and PERF outputs carry the documented keys.
set -u
bin="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
expect() { # description condition
    if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi
}
json=$("$bin" bench --grains 200 --steps 20 --repeat 2 --threads 1 --cache "$tmp" --json --quiet) || { echo "FAIL: bench exited $?"; exit 1; }
expect "a cached bed" "ls '$tmp'/impactdem-bench-200-*.h5 >/dev/null 2>&1"
for key in ns_per_particle_step grains steps threads; do
    expect "json has $key" "grep -q '\"$key\"' <<<'$json'"
done
expect "grains = 200" "grep -q '\"grains\":[[:space:]]*200[,}]' <<<'$json'"
expect "--json: stdout is the JSON document alone" "[ \"\$(head -n1 <<<'$json')\" = '{' ] && [ \"\$(tail -n1 <<<'$json')\" = '}' ]"
perf=$("$bin" bench --grains 200 --steps 20 --repeat 1 --threads 1 --cache "$tmp" --tile 3 --impact --quiet) || { echo "FAIL: tiled impact bench exited $?"; exit 1; }
expect "PERF line, 3 tiles = 600 grains, impact mode" "grep -q '^PERF mode=impact grains=600 steps=20 threads=1 ns_per_particle_step=[0-9.]*' <<<'$perf'"
"$bin" bench --grains 200 --tile 0 --cache "$tmp" >/dev/null 2>&1
expect "--tile 0 refused with exit 2" "[ $? -eq 2 ]"
# the OpenMP wait policy: the program's bounded spin unless the environment chose (src/cli/main.c)
own=$(env -u OMP_WAIT_POLICY -u GOMP_SPINCOUNT -u IMPACTDEM_OMP_WAIT "$bin" bench --grains 200 --steps 5 --repeat 1 \
      --threads 1 --cache "$tmp" --quiet)
expect "no wait policy given: the program's bounded spin" "grep -q 'OpenMP idle threads: GOMP_SPINCOUNT=1000 (set by impactdem)' <<<\"\$own\""
theirs=$(env -u GOMP_SPINCOUNT -u IMPACTDEM_OMP_WAIT OMP_WAIT_POLICY=PASSIVE "$bin" bench --grains 200 --steps 5 \
         --repeat 1 --threads 1 --cache "$tmp" --quiet)
expect "OMP_WAIT_POLICY given: the environment's" "grep -q 'OpenMP idle threads: OMP_WAIT_POLICY=PASSIVE (set in the environment)' <<<\"\$theirs\""
# more threads than processors: capped, with a warning, and the run goes on
warn=$("$bin" bench --grains 200 --steps 5 --repeat 1 --threads 1024 --cache "$tmp" --quiet 2>&1 >/dev/null); rc=$?
expect "--threads 1024: capped with a warning (exit $rc)" "[ $rc -eq 0 ] && grep -q 'warning: --threads 1024 is more than the' <<<'$warn'"
out=$("$bin" bench --grains 200 --cache /nonexistent-impactdem/cache 2>&1 >/dev/null); rc=$?
expect "an unusable --cache refused before preparing (exit 2, names the folder)" "[ $rc -eq 2 ] && grep -q 'nonexistent-impactdem' <<<\"\$out\""
exit $fail
