#!/usr/bin/env bash
# Run every libFuzzer harness of an IDM_FUZZ=ON build for SECONDS each.
#
#   bash fuzz/run_all.sh BUILD_DIR SECONDS
#
# Each harness starts from a copy of its committed seed corpus
# (fuzz/corpus/<harness>/), so runs never modify the repository. Prints
# the executions of each harness and fails on any crash, leak, timeout,
# out-of-memory or sanitizer report; the reproducer (crash-*, leak-*, ...)
# and the log are kept in BUILD_DIR/fuzz-runs/<harness>/.
set -u
build="${1:?usage: run_all.sh BUILD_DIR SECONDS}"
seconds="${2:?usage: run_all.sh BUILD_DIR SECONDS}"
here="$(cd "$(dirname "$0")" && pwd)"
build="$(cd "$build" && pwd)" || { echo "run_all: no build folder $1"; exit 1; }
runs="$build/fuzz-runs"
harnesses=(fuzz_params fuzz_bed_load fuzz_checkpoint_load)
# Leaks are checked per input (libFuzzer's -detect_leaks=1); the ones HDF5
# makes inside its own error paths are suppressed (fuzz/lsan.supp).
export ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:allocator_may_return_null=1}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$here/lsan.supp:print_suppressions=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
failed=0
summary=()
for h in "${harnesses[@]}"; do
    bin="$build/fuzz/$h"
    if [ ! -x "$bin" ]; then
        echo "run_all: $bin is missing (configure with CC=clang -DIDM_FUZZ=ON and build the 'fuzzers' target)"
        exit 1
    fi
    work="$runs/$h"
    rm -rf "$work"
    mkdir -p "$work/corpus"
    cp "$here/corpus/$h/"* "$work/corpus/"
    dict=()
    [ -f "$here/$h.dict" ] && dict=(-dict="$here/$h.dict")
    echo "== $h: ${seconds} s"
    (cd "$work" && "$bin" corpus "${dict[@]}" -max_total_time="$seconds" -print_final_stats=1 \
        -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 -max_len=65536 -close_fd_mask=1 \
        >"$work/log.txt" 2>&1)
    rc=$?
    execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$work/log.txt" | grep -o '[0-9]*$' | tail -1)
    rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$work/log.txt" | grep -o '[0-9]*$' | tail -1)
    cov=$(grep -o 'cov: [0-9]*' "$work/log.txt" | tail -1)
    artefacts=$(cd "$work" && ls -1 crash-* leak-* timeout-* oom-* slow-unit-* 2>/dev/null | grep -v '^slow-unit' || true)
    if [ "$rc" -ne 0 ] || [ -n "$artefacts" ] || grep -qE 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:' "$work/log.txt"; then
        echo "FAIL: $h exited $rc; reproducer: ${artefacts:-none}; log $work/log.txt:"
        grep -E -A40 'ERROR:|runtime error:|==[0-9]+==' "$work/log.txt" | head -80
        failed=$((failed + 1))
        summary+=("$h: FAILED after ${execs:-?} executions")
    else
        summary+=("$h: ${execs:-?} executions (${rate:-?}/s), ${cov:-cov ?}, no crash, leak or sanitizer report")
    fi
done
echo "== fuzz summary (${seconds} s each)"
printf '  %s\n' "${summary[@]}"
[ "$failed" -eq 0 ]
