#!/usr/bin/env bash
# The include graph of src/, reduced from the sources' #include lines:
# between folders, and between the modules (file basenames) of each folder.
# Fails (exit 1) on an upward arrow (a folder including one that stands
# above it) or on a cycle between the modules of a folder.
#
#   bash tools/include_graph.sh [SRC_DIR]
#
# The layers, bottom first: each folder may use only itself and what is
# listed before it (docs/extending.md, "Layers and libraries"):
#   util      clocks, progress, random numbers, IDM_ASSERT (headers only)
#   core      parameters, the world, neighbours, the force kernel, beds as data
#   model     eq. (4.2) and its integrator
#   io        bed files, sealed files, exports, imports, pictures, movies
#   run       bed preparation, impacts, checkpoints, sweeps
#   analysis  run folders, fits, reports, the paper's protocol
#   cli       the program
# A public header include/impactdem/X.h belongs to the folder of src/*/X.c
# (or to the table below when no such file exists). A module is a file's
# basename: X.h and X.c are one module, so a cycle between modules is a
# cycle between concepts.
set -euo pipefail
src=${1:-"$(dirname "$0")/../src"}
layers=(util core model io run analysis cli)
declare -A rank
for i in "${!layers[@]}"; do rank[${layers[$i]}]=$i; done
# public headers without a .c of their name
declare -A public_home=([status]=core [contact]=core [types]=core [sweep]=run [analyze]=analysis [paper_report]=analysis [version]=util [impactdem]=cli)

# the folder of every .c, by basename (one find, not one per include)
declare -A c_home
while IFS= read -r c; do
    b=$(basename "$c" .c)
    [[ -z ${c_home[$b]:-} ]] && c_home[$b]=$(basename "$(dirname "$c")")
done < <(find "$src" -name '*.c' | sort)

home_of_public() { # X.h -> folder
    local base=${1%.h}
    if [[ -n ${public_home[$base]:-} ]]; then echo "${public_home[$base]}"; return; fi
    echo "${c_home[$base]:-?}"
}

edges=$(mktemp)
trap 'rm -f "$edges" "$edges".*' EXIT
status=0
while IFS= read -r file; do
    rel=${file#"$src"/}
    folder=${rel%%/*}
    module=$(basename "${rel%.*}")
    while IFS= read -r inc; do
        case $inc in
        impactdem/*) to=$(home_of_public "${inc#impactdem/}"); tomod=$(basename "${inc%.h}") ;;
        */*) to=${inc%%/*}; tomod=$(basename "${inc%.h}") ;;
        *) to=$folder; tomod=${inc%.h} ;;
        esac
        [[ $to == "?" ]] && { echo "unknown home for $inc (in $rel)"; status=1; continue; }
        echo "$folder $to $module $tomod $rel $inc" >> "$edges"
    done < <(sed -n 's/^#include "\([^"]*\)".*/\1/p' "$file")
done < <(find "$src" -name '*.[ch]' | sort)

echo "Folders (A -> B: files of A including headers of B):"
awk '$1 != $2 {print $1 " -> " $2}' "$edges" | sort | uniq -c | awk '{print "  " $2 " " $3 " " $4 "  (" $1 ")"}'
while read -r from to rest; do
    [[ -z ${rank[$from]:-} || -z ${rank[$to]:-} ]] && { echo "folder not in the layers: $from or $to"; status=1; continue; }
    if (( rank[$to] > rank[$from] )); then
        echo "UPWARD: $rest"
        status=1
    fi
done < <(awk '$1 != $2' "$edges")

echo "Modules within each folder (a -> b: a includes b's header):"
for f in "${layers[@]}"; do
    awk -v f="$f" '$1 == f && $2 == f && $3 != $4 {print $3, $4}' "$edges" | sort -u > "$edges.$f"
    [[ -s $edges.$f ]] || continue
    echo "  $f: $(awk '{printf "%s%s->%s", (NR > 1 ? ", " : ""), $1, $2}' "$edges.$f")"
    if ! tsort "$edges.$f" > /dev/null 2> "$edges.err"; then
        echo "CYCLE in $f: $(tr '\n' ' ' < "$edges.err")"
        status=1
    fi
done
exit $status
