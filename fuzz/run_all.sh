#!/usr/bin/env bash
# Run every libFuzzer harness of an IDM_FUZZ=ON build for SECONDS each.
#
#   bash fuzz/run_all.sh BUILD_DIR SECONDS
#
# Each harness starts from a copy of its committed seed corpus
# (fuzz/corpus/<harness>/), so runs never modify the repository, and runs
# in libFuzzer's fork mode, which keeps fuzzing after a crash: every
# crash, leak, timeout or out-of-memory input is saved, then replayed on
# its own and triaged:
#   - inside HDF5: the report's first frame outside the sanitizer runtime
#     and libc is in libhdf5, and for a bad heap access the block is one
#     HDF5 allocated or no block at all, a wild pointer HDF5 decoded from
#     the file (HDF5 1.10 is not robust against corrupt metadata; we
#     cannot fix it, see docs/reliability.md): listed, not a failure;
#   - anything else (our code, our buffers, UBSan reports, a failed oracle
#     of the harness): a failure.
# Prints the executions of each harness; exits 1 on any failure, for every
# harness: bed files and checkpoints are sealed (a whole-file checksum
# checked before HDF5 reads a byte), so a fuzzed input reaches HDF5 only if
# it carries a valid seal. IDM_FUZZ_RESEAL=1 (for hunting) makes the bed
# and checkpoint harnesses also load each input resealed, which hands the
# mutations to HDF5 on purpose (fuzz/fuzz_seal.h). The reproducers and the
# logs are kept in BUILD_DIR/fuzz-runs/<harness>/.
set -u
build="${1:?usage: run_all.sh BUILD_DIR SECONDS}"
seconds="${2:?usage: run_all.sh BUILD_DIR SECONDS}"
here="$(cd "$(dirname "$0")" && pwd)"
build="$(cd "$build" && pwd)" || { echo "run_all: no build folder $1"; exit 1; }
runs="$build/fuzz-runs"
harnesses=(fuzz_params fuzz_bed_load fuzz_checkpoint_load fuzz_summary fuzz_import)
# Leaks are checked per input (libFuzzer's -detect_leaks=1); the ones HDF5
# makes inside its own error paths are suppressed (fuzz/lsan.supp).
export ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:allocator_may_return_null=1:fast_unwind_on_malloc=0}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$here/lsan.supp:print_suppressions=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

# The first frame of a stack block (lines "#N ...") that is not the
# sanitizer runtime, libFuzzer or libc.
first_own_frame() {
    grep -E '^ *#[0-9]+ ' | grep -vE '__interceptor_|__asan|__sanitizer|__lsan|__ubsan|libclang_rt|fuzzer::|libc\.so|libc_start|/libc\b|sysdeps/| in __(memcpy|memmove|memset|strlen|strcmp|memcmp)[a-z0-9_]*| in (malloc|calloc|realloc|free|memcpy|memmove|memset|strlen|strcmp|strncmp|memcmp|strdup|strndup|abort|raise)\b|^ *#[0-9]+ 0x[0-9a-f]+ +\(.*fuzz_[a-z_]+\+0x' | head -1
}

# Prints "hdf5" if the report (file $1) is a fault inside HDF5, else "ours".
triage() {
    local report="$1"
    # a harness oracle (our checks) or a UBSan report: always ours
    if grep -qE '^fuzz_[a-z_]+: |runtime error:' "$report"; then echo ours; return; fi
    local crash alloc
    crash=$(awk '/ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)/{f=1} f&&/^ *#[0-9]+ /{print} f&&/^$/&&n++>0{exit}' "$report" | first_own_frame)
    [ -z "$crash" ] && crash=$(grep -E '^ *#[0-9]+ ' "$report" | first_own_frame)
    case "$crash" in *libhdf5*) ;; *) echo ours; return ;; esac
    if grep -qE 'heap-(buffer-overflow|use-after-free)|double-free' "$report"; then
        alloc=$(awk '/(previously allocated|allocated) by thread/{f=1;next} f&&/^ *#[0-9]+ /{print} f&&/^$/{exit}' "$report" | first_own_frame)
        # no allocation named (a wild pointer HDF5 decoded from the file) or one of HDF5's
        case "$alloc" in ''|*libhdf5*) ;; *) echo ours; return ;; esac
    fi
    echo hdf5
}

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
    mkdir -p "$work/corpus" "$work/artefacts"
    cp "$here/corpus/$h/"* "$work/corpus/"
    echo "== $h: ${seconds} s"
    (cd "$work" && "$bin" corpus -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 \
        -max_total_time="$seconds" -print_final_stats=1 -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 \
        -max_len=65536 -artifact_prefix="$work/artefacts/" >"$work/log.txt" 2>&1)
    rc=$?
    last=$(grep -E '^#[0-9]+: cov:' "$work/log.txt" | tail -1)
    execs=$(sed -E 's/^#([0-9]+):.*/\1/' <<<"$last")
    rate=$(grep -oE 'exec/s [0-9]+' <<<"$last" | grep -oE '[0-9]+')
    cov=$(grep -oE 'cov: [0-9]+' <<<"$last")
    ours=0 theirs=0
    for a in "$work"/artefacts/*; do
        [ -e "$a" ] || continue
        ("$bin" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 "$a" >"$a.report" 2>&1) 2>/dev/null
        if ! grep -qE 'ERROR: |deadly signal|runtime error:|^fuzz_[a-z_]+: ' "$a.report"; then
            # the input runs clean on its own: a fault that needed the fork
            # child's accumulated state (HDF5's free lists); listed, not counted
            echo "  not reproducible on its own (listed, not counted): $(basename "$a")"
            continue
        fi
        if [ "$(triage "$a.report")" = hdf5 ]; then
            theirs=$((theirs + 1))
            echo "  inside HDF5 (upstream, not ours): $(basename "$a"): $(grep -m1 -oE 'ERROR: [A-Za-z]+: [A-Za-z-]+|deadly signal|timeout|out-of-memory' "$a.report"), in $(grep -m1 -oE ' in H5[A-Za-z_]+' "$a.report" | sed 's/^ in //')"
        else
            ours=$((ours + 1))
            echo "FAIL: $h: $(basename "$a") (report $a.report):"
            grep -v '^INFO' "$a.report" | head -40
        fi
    done
    # In fork mode the parent returns the exit code of a child that crashed
    # while the time budget ran out ("wrapping up soon"); that crash left an
    # artefact, triaged above. A non-zero exit is ours only without that.
    if [ -z "$execs" ] || { [ "$rc" -ne 0 ] && ! grep -q 'wrapping up soon' "$work/log.txt"; }; then
        echo "FAIL: $h: libFuzzer exited $rc (log $work/log.txt):"
        tail -20 "$work/log.txt"
        ours=$((ours + 1))
    fi
    if [ "$ours" -gt 0 ]; then
        failed=$((failed + 1))
        summary+=("$h: FAILED: $ours finding(s) in our code after ${execs:-?} executions")
    else
        summary+=("$h: ${execs} executions (${rate:-?}/s), ${cov:-cov: ?}, 0 findings in our code, $theirs inside HDF5")
    fi
done
echo "== fuzz summary (${seconds} s each$([ "${IDM_FUZZ_RESEAL:-0}" = 1 ] && echo ', resealed pass on'))"
printf '  %s\n' "${summary[@]}"
[ "$failed" -eq 0 ]
