#!/usr/bin/env bash
# sweep / reproduce command lines: bad input exits 2 with a message naming it.
set -u
bin="$1"; here="$(cd "$(dirname "$0")" && pwd)"
. "$here/common.sh"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
check() { # expected-message command...
    local want="$1"; shift
    local out rc
    out=$("$@" 2>&1 >/dev/null); rc=$?
    if [ "$rc" -eq 2 ] && grep -qF -- "$want" <<<"$out"; then ok; else bad "'$*' exited $rc: $out (wanted '$want')"; fi
}
printf '[sweep]\nd = 0.02\nrho_ratio = 1\nvi = 1\n[contact]\ngama = 1\n' > "$tmp/typo.ini"
printf '[sweep]\nd = 0.02:0.01:0.01\nrho_ratio = 1\nvi = 1\n' > "$tmp/range.ini"
check "the plan file PLAN.ini is required" "$bin" sweep
check "--out DIR is required" "$bin" sweep "$here/tiny.ini"
check "cannot open plan" "$bin" sweep "$tmp/missing.ini" --out "$tmp/x"
check "typo.ini:6: unknown key 'gama'" "$bin" sweep "$tmp/typo.ini" --out "$tmp/x"
check "range.ini:2: d: bad range" "$bin" sweep "$tmp/range.ini" --dry-run
check "--workers 0" "$bin" sweep "$here/tiny.ini" --out "$tmp/x" --workers 0
check "not an integer" "$bin" sweep "$here/tiny.ini" --out "$tmp/x" --threads two
check "unexpected argument" "$bin" sweep "$here/tiny.ini" extra --out "$tmp/x"
check "--scale and --out are required" "$bin" reproduce
check "expected quick, paper, tiny, friction or friction-tiny" "$bin" reproduce --scale huge --out "$tmp/x"
expect "nothing written for refused plans" test ! -e "$tmp/x"
out=$("$bin" sweep "$here/tiny.ini" --dry-run)
expect "dry run lists the bed" grep -q "w32_h14.5_s1 .* 484 .* 3 " <<<"$out"
expect "dry run gives the cost" grep -q "total .* particle-steps .* h" <<<"$out"
expect "dry run lists 3 runs" test "$(grep -c '^  d4_rho1_' <<<"$out")" -eq 3
# three runs of equal cost: two ranks hold 2 and 1 of them, more ranks one each
expect "dry run spreads 3 equal runs over ranks" grep -qF "the busiest holds 66.7 % at N = 2, 33.3 % at N = 4, 33.3 % at N = 8" <<<"$out"
check "--progress-every must be > 0" "$bin" sweep "$here/tiny.ini" --out "$tmp/x" --progress-every 0
check "--progress-every must be > 0" "$bin" reproduce --scale tiny --out "$tmp/x" --progress-every 0
# one process: a progress line also during a run, naming it and how far it is (tiny runs last ~1 s)
"$bin" sweep "$here/tiny.ini" --out "$tmp/p" --workers 1 --progress-every 0.05 2>"$tmp/p.err" >/dev/null
expect "progress lines during a run in one process" grep -qE "1 running \(d4_rho1_v0\.3_x0\.5_s1 at t = [0-9.e-]+ s\), 2 remaining, ETA" "$tmp/p.err"
expect "progress lines during a bed's preparation in one process" grep -qE "bed w32_h14\.5_s1: sediment, [0-9.e+-]+ s simulated in [0-9.e+-]+ of the [0-9.e+-]+ steps the plan expects" "$tmp/p.err"
expect "the ETA at the run's own speed once it is measured" grep -qF "(at this sweep's present speed)" "$tmp/p.err"
"$bin" sweep --help >/dev/null; expect "help exits 0" test $? -eq 0
finish
