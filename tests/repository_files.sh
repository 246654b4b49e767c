#!/usr/bin/env bash
# The repository holds small text and figures only: no tracked file over
# 1 MB, and none of the generated binary kinds a run or a campaign makes
# (beds, series, checkpoints: HDF5, the frames file, movies), except the
# small fixtures tests and fuzzers start from (tests/data/, fuzz/corpus/:
# at most 64 kB each). Outside a git
# checkout there is nothing to check, and the test says so.
set -u
src=$1
if ! git -C "$src" rev-parse --git-dir >/dev/null 2>&1; then
    echo "not a git checkout: nothing to check"
    exit 0
fi
fail=0
while read -r size f; do
    if [ "$size" -gt 1048576 ]; then echo "FAIL: $f is $size bytes (over 1 MB)"; fail=1; fi
    case "$f" in
        tests/data/*|fuzz/corpus/*)
            if [ "$size" -gt 65536 ]; then echo "FAIL: $f is a fixture of $size bytes (over 64 kB)"; fail=1; fi ;;
        *.h5|*.idmf|*.mp4) echo "FAIL: $f is generated binary data"; fail=1 ;;
    esac
done < <(cd "$src" && git ls-files -z | xargs -0 stat -c '%s %n' 2>/dev/null)
exit $fail
