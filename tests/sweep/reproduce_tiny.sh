#!/usr/bin/env bash
# `impactdem reproduce --scale tiny` end to end: plans, both sweeps, analysis,
# figures and REPORT.md; a second invocation runs nothing; a folder holding
# another scale is refused.
set -u
bin="$1"; here="$(cd "$(dirname "$0")" && pwd)"
. "$here/common.sh"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
R="$tmp/R"
t0=$(date +%s.%N)
"$bin" reproduce --scale tiny --out "$R" --quiet >"$tmp/out" 2>"$tmp/err"; rc=$?
expect "reproduce exits 0 (got $rc: $(tail -3 "$tmp/err"))" test "$rc" -eq 0
expect "cost printed before running" grep -q "estimated .* particle-steps" "$tmp/out"
for f in plan.ini sphere/plan.ini sweep.json sphere/sweep.json REPORT.md analysis.json; do
    expect "$f written" test -s "$R/$f"
done
expect "4 main runs done" test "$(json_num "$R/sweep.json" done)" = 4
expect "4 sphere runs done" test "$(json_num "$R/sphere/sweep.json" done)" = 4
for n in 1 2 3 4 5 6 7; do expect "fig$n.gp" test -s "$R/fig$n.gp"; done
if command -v gnuplot >/dev/null; then
    # the figures the tiny data can fill; the others may be placeholders
    for n in 1 2 7; do expect "fig$n.png" test -s "$R/fig$n.png"; done
    echo "figures drawn: $(cd "$R" && ls fig*.png | tr '\n' ' ')"
fi
rep="$R/REPORT.md"
for s in "| alpha: delta/d" "| beta:" "| A of eq. (2.1)" "| a_z of eq. (4.2)" "| a_v of eq. (4.2)" \
         "| d_1/d at rho = rho_g" "| c of d_1/d" "| t_s/tau_z plateau" "t_s against the runs | within 20 %" \
         "delta against the runs | within 50 %" "## Side study: mass_model = sphere" "| slab (main sweep) |" \
         "| sphere |" "## What this scale gives up" "Mass model: **slab**" "| contact.gamma | 0.065 |"; do
    expect "REPORT.md has '$s'" grep -qF -- "$s" "$rep"
done
# the side study's figure: its data, a row for each of the 4 slab and 4 sphere runs at rho = rho_g
expect "side_study.csv: 4 slab rows" test "$(grep -c '^slab,' "$R/side_study.csv")" = 4
expect "side_study.csv: 4 sphere rows" test "$(grep -c '^sphere,' "$R/side_study.csv")" = 4
expect "side_study.gp written" test -s "$R/side_study.gp"
if command -v gnuplot >/dev/null; then expect "side_study.png drawn" test -s "$R/side_study.png"; fi
# provenance: every run names the binary that made it, and the report counts them
commit=$("$bin" --version | sed -nE 's/.*\(source commit ([^)]+)\)$/\1/p')
expect "--version names a source commit" test -n "$commit"
expect "every summary.json records that commit" \
    test "$(grep -l "\"program_commit\":[[:space:]]*\"$commit\"" "$R"/runs/*/summary.json "$R"/sphere/runs/*/summary.json | wc -l)" = 8
expect "every summary.json lists that commit among the binaries that made it, from step 0" \
    test "$(grep -h -A3 '"program_commits":' "$R"/runs/*/summary.json "$R"/sphere/runs/*/summary.json | tr -d '\n\t ' |
            grep -o "\"commit\":\"$commit\",\"from_step\":0}]" | wc -l)" = 8
expect "REPORT.md counts the 8 runs under it" grep -qF "Code: the 8 finished runs were finished by source commit \`$commit\` (8)" "$rep"
expect "undetermined quantities are null, not numbers" grep -q "| beta: .* | null | null | .* | not determined" "$rep"
t1=$(date +%s.%N)
cp "$R/sweep.json" "$tmp/sweep.first.json"
"$bin" reproduce --scale tiny --out "$R" --quiet >/dev/null 2>&1; rc=$?
expect "second reproduce exits 0" test "$rc" -eq 0
expect "second reproduce runs nothing: sweep.json as it was" cmp -s "$tmp/sweep.first.json" "$R/sweep.json"
echo "second invocation: $(awk -v a="$(date +%s.%N)" -v b="$t1" "BEGIN{printf \"%.1f\", a - b}") s"
expect "a complete reproduction is not marked partial" bash -c "! grep -q '^\*\*Partial\*\*' '$rep'"
# a full disk (a 50 kB file-size limit: fig1.csv is ~100 kB) while the report is rewritten: an error naming
# the file, and every earlier output as it was, no temporary file left
D="$tmp/D"; cp -r "$R" "$D"
(cd "$D" && md5sum fig1.csv REPORT.md analysis.json) > "$tmp/D.md5"
(trap '' XFSZ; ulimit -f 50; "$bin" reproduce --scale tiny --out "$D" --report-only --quiet) >/dev/null 2>"$tmp/D.err"; rc=$?
expect "full disk: report-only fails (got $rc)" test "$rc" -ne 0
expect "full disk: the error names the file" grep -q "fig1.csv.*File too large" "$tmp/D.err"
expect "full disk: the earlier outputs are intact" bash -c "cd '$D' && md5sum --quiet -c '$tmp/D.md5'"
expect "full disk: no temporary file left" test -z "$(find "$D" -name '*.tmp.*')"
# --report-only on a folder with a run missing: a partial report, nothing run
P="$tmp/P"; cp -r "$R" "$P"
first=$(ls "$P/runs" | head -1)
rm -rf "$P/runs/$first"
"$bin" reproduce --scale tiny --out "$P" --report-only --quiet >/dev/null 2>&1; rc=$?
expect "report-only exits 0 (got $rc)" test "$rc" -eq 0
expect "report-only ran nothing" test ! -e "$P/runs/$first"
expect "report-only marks the report partial" grep -q '^\*\*Partial\*\*: 1 of the 4 main runs' "$P/REPORT.md"
expect "report-only analysed the 3 others" grep -q "3 analysed" "$P/REPORT.md"
# the tiny side study's runs all stop at its 20 ms time limit, and the side study's section says so;
# one of them made to have reached the floor is counted there too
expect "side-study runs at the time limit are reported" \
    grep -qF "**0 of the side study's runs reached the floor of their bed and 4 the time limit**" "$P/REPORT.md"
side_run=$(ls "$P/sphere/runs" | head -1)
unseal "$P/sphere/runs/$side_run/summary.json"
sed -i 's/"touched_floor":[[:space:]]*false/"touched_floor": true/' "$P/sphere/runs/$side_run/summary.json"
"$bin" reproduce --scale tiny --out "$P" --report-only --quiet >/dev/null 2>&1
expect "a side-study run at the floor is reported" \
    grep -qF "**1 of the side study's runs reached the floor of their bed and 4 the time limit**" "$P/REPORT.md"
# a run resumed by another binary than the one that started it is counted as such
sed -i -E 's/"program_commits":[[:space:]]*\[\{/"program_commits": [{"commit": "0123456789ab", "from_step": 0}, {/' \
    "$P/sphere/runs/$side_run/summary.json"
"$bin" reproduce --scale tiny --out "$P" --report-only --quiet >/dev/null 2>&1
expect "a run made by two binaries is counted" grep -qF "; 1 run was made by more than one binary;" "$P/REPORT.md"
# the separation at equal h/d, on depths written in: delta/d = 2 h/d at d = 4 mm, 6 h/d for the 5 mm run
# at v_i = 0.5 (whose h/d lies between the 4 mm runs'), so that log-log interpolation gives exactly 3;
# the 5 mm run at v_i = 0.3 (h/d 20 % below the 4 mm range) is not compared
set_delta() { # RUN_FOLDER FACTOR: delta = FACTOR h
    local h; h=$(json_num "$1/summary.json" h)
    unseal "$1/summary.json"
    sed -i -E "s/(\"delta\":[[:space:]]*)[^,]*/\1$(awk -v h="$h" -v f="$2" 'BEGIN{printf "%.17g", f * h}')/" "$1/summary.json"
}
for r in "$P"/sphere/runs/d4_*; do set_delta "$r" 2; done
set_delta "$P/sphere/runs/d5_rho1_v0.5_x0.5_s1" 6
"$bin" reproduce --scale tiny --out "$P" --report-only --quiet >/dev/null 2>&1
expect "separation at equal h/d: 3 from one run, interpolated" grep -qF "| 3 (1 run; 3 – 3) |" "$P/REPORT.md"
"$bin" reproduce --scale quick --out "$R" --dry-run >/dev/null 2>"$tmp/err"; rc=$?
expect "another scale in the same folder refused" test "$rc" -eq 2
expect "refusal names the folder" grep -q "holds another reproduction" "$tmp/err"
"$bin" reproduce --scale quick --out "$tmp/Q" --dry-run >"$tmp/q" 2>&1; rc=$?
expect "quick dry run" test "$rc" -eq 0
hours=$(grep -m1 "main sweep" "$tmp/q" | sed -E 's/.*= ([0-9.]+) h.*/\1/')
side=$(grep -m1 "side study" "$tmp/q" | sed -E 's/.*= ([0-9.]+) h.*/\1/')
expect "quick estimated under an hour ($hours + $side h)" awk -v a="$hours" -v b="$side" "BEGIN{exit !(a + b < 1)}"
echo "measured: $(awk -v a="$(date +%s.%N)" -v b="$t0" "BEGIN{printf \"%.1f\", a - b}") s"
finish
