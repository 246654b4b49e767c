# Shared by the studies' run.sh scripts (sourced, POSIX sh, after STUDY and
# WORK are set): the options they all take, the program, the campaign's
# d = 20 mm bed, and reading a summary.json.
IMPACTDEM=${IMPACTDEM:-$(cd "$(dirname "$0")/../.." && pwd)/build/impactdem}
BED=
THREADS=1

# study_option OPTION VALUE: --bed, --work, --threads, --impactdem; fails for any other
study_option() {
    case "$1" in
        --bed|--work|--threads|--impactdem) ;;
        *) return 1 ;;
    esac
    [ $# -ge 2 ] || { echo "$STUDY: $1 needs a value" >&2; exit 2; }
    case "$1" in
        --bed) BED=$2 ;;
        --work) WORK=$2 ;;
        --threads) THREADS=$2 ;;
        --impactdem) IMPACTDEM=$2 ;;
    esac
}

unknown_option() {
    echo "$STUDY: unknown option '$1' (see the head of $0)" >&2
    exit 2
}

need_impactdem() {
    [ -x "$IMPACTDEM" ] || { echo "$STUDY: no impactdem at '$IMPACTDEM' (build it, or pass --impactdem)" >&2; exit 1; }
}

# campaign_bed DIR THREADS: the paper campaign's bed w160_h77_s1 (160 mm,
# 12,848 grains, seed 1), prepared into DIR unless it is there; prints its path.
campaign_bed() {
    bed=$1/bed-w160_h77_s1.h5
    if [ ! -f "$bed" ]; then
        echo "$STUDY: preparing the bed (12,848 grains; about 5 min on one core)" >&2
        "$IMPACTDEM" prepare --out "$bed" --width 0.16 --grains 12848 --seed 1 --threads "$2" --quiet >&2
    fi
    echo "$bed"
}

# study_setup: after the options: the program checked, WORK made, the bed
# prepared unless --bed gave one
study_setup() {
    need_impactdem
    mkdir -p "$WORK"
    [ -n "$BED" ] || BED=$(campaign_bed "$WORK" "$THREADS")
}

# value KEY FILE: the number after "KEY": in a summary.json (its first occurrence)
value() {
    awk -v k="\"$1\":" '{ for (i = 1; i < NF; i++) if ($i == k) { v = $(i + 1); sub(/,$/, "", v); print v; exit } }' "$2"
}
