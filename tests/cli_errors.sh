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
# the roots of the AVX-512 pass: the program's choice, from the environment
check "IDM_ROOTS='fast': expected auto, hardware or fma" env IDM_ROOTS=fast "$bin" config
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
# bed files: inspect, export, render
printf 'grain,x,y\n1,0.1,0.2\n' > "$tmp/corrupt.h5"
check "missing.h5': No such file" "$bin" inspect "$tmp/missing.h5"
check "corrupt.h5': not an HDF5 file" "$bin" inspect "$tmp/corrupt.h5"
check "a bed file (BED.h5) is required" "$bin" inspect
check "unexpected argument 'extra'" "$bin" inspect "$tmp/corrupt.h5" extra
check "do not apply" "$bin" inspect "$tmp/corrupt.h5" --set contact.gamma=0.1
check "give --lammps FILE and/or --vtk FILE" "$bin" export "$tmp/corrupt.h5"
check "missing.h5': No such file" "$bin" export "$tmp/missing.h5" --vtk "$tmp/out.vtp"
check "not an HDF5 file" "$bin" export "$tmp/corrupt.h5" --lammps "$tmp/out.data" --vtk "$tmp/out.vtp"
check "is the same file as" "$bin" export "$tmp/corrupt.h5" --lammps "$tmp/out" --vtk "$tmp/out"
check "--png FILE is required" "$bin" render "$tmp/corrupt.h5"
check "--color 'rainbow': must be speed, pressure, id or spin" "$bin" render "$tmp/corrupt.h5" --png "$tmp/out.png" --color rainbow
check "--width-px 0: must be between 16 and 16384" "$bin" render "$tmp/corrupt.h5" --png "$tmp/out.png" --width-px 0
check "--width-px 'wide' is not an integer" "$bin" render "$tmp/corrupt.h5" --png "$tmp/out.png" --width-px wide
check "missing.h5': No such file" "$bin" render "$tmp/missing.h5" --png "$tmp/out.png"
check "corrupt.h5': not an HDF5 file" "$bin" render "$tmp/corrupt.h5" --png "$tmp/out.png"
[ -z "$(ls -A "$tmp" | grep -v -e typo.ini -e neg.ini -e corrupt.h5)" ] || { echo "FAIL: files were written"; fail=$((fail + 1)); }
echo "cli_errors: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
