#!/usr/bin/env bash
# Command-line errors: each bad input exits 2 with a message naming it, and writes nothing.
set -u
bin="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
check() { # expected-message command...
    local want="$1"; shift
    local out rc
    out=$("$@" 2>&1 >/dev/null); rc=$?
    if [ "$rc" -eq 2 ] && grep -qF -- "$want" <<<"$out"; then
        pass=$((pass + 1))
    else
        echo "FAIL: '$*' exited $rc, message: $out (wanted '$want')"; fail=$((fail + 1))
    fi
}
printf '[contact]\ngama = 1\n' > "$tmp/typo.ini"
printf '[contact]\ngamma = -2\n' > "$tmp/neg.ini"
check "unknown command" "$bin" frobnicate
check "--vn is required" "$bin" collide
check "not a finite number" "$bin" collide --vn abc
check "unknown key 'gama'" "$bin" collide --vn 1 --config "$tmp/typo.ini"
check "typo.ini:2" "$bin" collide --vn 1 --config "$tmp/typo.ini"
check "out of range" "$bin" collide --vn 1 --config "$tmp/neg.ini"
check "cannot open configuration file" "$bin" config --config "$tmp/missing.ini"
check "expected section.key=value" "$bin" config --set gamma
check "unknown section [nope]" "$bin" config --set nope.x=1
check "not finite" "$bin" config --set contact.gamma=inf
check "--threads" "$bin" collide --vn 1 --threads 0
[ -z "$(ls -A "$tmp" | grep -v -e typo.ini -e neg.ini)" ] || { echo "FAIL: files were written"; fail=$((fail + 1)); }
echo "cli_errors: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
