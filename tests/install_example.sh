#!/usr/bin/env bash
# The library as a user meets it: `cmake --install` into a temporary
# prefix, then examples/drop built out of tree against it twice, with
# find_package(impactdem) and with `pkg-config --cflags --libs impactdem`,
# and run (one thread: the same bits as any other count).
#   bash tests/install_example.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log" || { cat "$tmp/install.log"; fail "cmake --install"; }
for f in bin/impactdem include/impactdem/impactdem.h include/impactdem/version.h lib/libimpactdem_engine.a \
         lib/cmake/impactdem/impactdemConfig.cmake lib/pkgconfig/impactdem.pc lib/pkgconfig/impactdem-engine.pc; do
    [ -e "$tmp/prefix/$f" ] || fail "not installed: $f"
done
# the public headers stand alone: no internal header is installed or needed
[ -z "$(ls "$tmp/prefix/include/impactdem" | grep -v '\.h$')" ] || fail "non-header files installed in include/"
"$tmp/prefix/bin/impactdem" --version > /dev/null || fail "the installed program does not run"
# its data (the reproduction's plans) found beside it: the same text as the source tree's
"$tmp/prefix/bin/impactdem" reproduce --scale tiny --out "$tmp/repro" --dry-run > "$tmp/repro.log" 2>&1 ||
    { cat "$tmp/repro.log"; fail "the installed program does not find its plans"; }
cmp -s "$tmp/repro/plan.ini" "$src/share/impactdem/plans/tiny.ini" || fail "the installed plan differs from share/"

# 1. CMake package
cmake -S "$src/examples/drop" -B "$tmp/cmake" -DCMAKE_PREFIX_PATH="$tmp/prefix" > "$tmp/cmake.log" 2>&1 ||
    { cat "$tmp/cmake.log"; fail "find_package(impactdem)"; }
cmake --build "$tmp/cmake" > "$tmp/build.log" 2>&1 || { cat "$tmp/build.log"; fail "building the example with CMake"; }
# the engine target alone: nothing of HDF5 or cairo on its link line
link=$(cat "$tmp"/cmake/CMakeFiles/drop.dir/link.txt)
[[ $link != *hdf5* && $link != *cairo* ]] || fail "impactdem::engine drags in HDF5 or cairo: $link"
out_cmake=$("$tmp/cmake/drop" 20 1) || fail "the CMake-built example failed: $out_cmake"
echo "$out_cmake"

# 2. pkg-config, the whole library
export PKG_CONFIG_PATH="$tmp/prefix/lib/pkgconfig"
flags=$(pkg-config --cflags --libs impactdem) || fail "pkg-config impactdem"
cc -O2 -o "$tmp/drop-pc" "$src/examples/drop/drop.c" $flags || fail "building the example with pkg-config"
out_pc=$("$tmp/drop-pc" 20 1) || fail "the pkg-config-built example failed: $out_pc"
[ "$out_pc" = "$out_cmake" ] || fail "the two builds disagree"
# and the engine's own module, through the example's Makefile: it links alone
engine=$(pkg-config --libs impactdem-engine)
[[ $engine != *hdf5* && $engine != *cairo* ]] || fail "impactdem-engine.pc drags in HDF5 or cairo: $engine"
cp -r "$src/examples/drop" "$tmp/make"
rm -f "$tmp/make/drop"
make -s -C "$tmp/make" MODULE=impactdem-engine > "$tmp/make.log" 2>&1 || { cat "$tmp/make.log"; fail "make MODULE=impactdem-engine"; }
out_make=$("$tmp/make/drop" 20 1) || fail "the engine-only example failed: $out_make"
[ "$out_make" = "$out_cmake" ] || fail "the engine-only build disagrees"
echo "install_example: installed, found by CMake and pkg-config (impactdem, impactdem-engine), built and run three times with the same output"
