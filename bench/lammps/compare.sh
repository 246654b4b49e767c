#!/bin/sh
# impactdem against LAMMPS on the same settled bed, with the same contact
# model, time step and number of steps, in one run of this script:
#   1. the cost of steps at rest (ns per particle-step, median of --repeat
#      repetitions) for impactdem on 1 and 2 threads and LAMMPS on 1 and 2
#      MPI ranks, and their ratios;
#   2. an impact (30 d_g, rho = rho_g, at --vi, for --impact-ms after the
#      first contact, or with --impact-ms whole as long as impactdem's stop
#      rule lets its run go on) in both, with the two z(t) side by side, so
#      that the comparison is of the same physics, and each code's delta
#      (the largest depth) and t_s (its time); with --perturb K, K more
#      impacts in each code at v_i (1 + k 1e-12), k = 1..K: the spread of
#      z(t) that chaos alone gives, against which the codes' difference is
#      judged (the first time each passes 1e-3 relative is printed).
#
# The model in LAMMPS: pair_style granular with `hertz` normal force
# F = k_n a xi, a = sqrt(R_eff xi), i.e. k_n sqrt(R_eff) xi^{3/2}, which is
# impactdem's k_ref sqrt(R_eff / R_ref) xi^{3/2} for k_n = k_ref / sqrt(R_ref);
# `damping velocity` (F = eta v_n, eta = gamma); no tangential force
# (linear_nohistory 0 0); fix wall/gran with the same law for the three walls
# (a wall has R_eff = R_i in both codes); masses are impactdem's (the export
# writes density = m / (pi d^3 / 6)), the projectile's by the slab model.
#
# --mu M: friction in both, everywhere (grains, walls, projectile): LAMMPS's
# `tangential mindlin k_t x_t M` with k_t = 3 (1 - nu) / (2 - nu) k_n
# (impactdem's friction.kt = 0, from material.poisson_ratio) and x_t =
# friction.damping_ratio (eta_t = x_t eta_n with `damping velocity`), the
# grains integrated as discs (`fix nve/sphere disc`, I = m R^2 / 2, the
# slab's inertia); impactdem with friction.mu = M and LAMMPS's rules for a
# new contact's history and a slip (friction.interpolate_start = false,
# friction.reset_with_dashpot = true; impactdem's defaults start the history
# when the surfaces met and hold the spring alone inside the Coulomb limit
# on a slip). docs/model.md, "Friction".
#
# usage: bench/lammps/compare.sh [--grains N] [--steps S] [--repeat K]
#            [--threads "1 2"] [--impact-ms T|whole | --no-impact] [--no-rest]
#            [--vi V] [--mu M] [--dt DT] [--set KEY=VALUE]... [--perturb K]
#            [--impactdem PATH] [--work DIR]
# --dt sets the impact's time step in both codes (default: impactdem's
# integration.dt), for convergence studies of either code
# (docs/friction/lammps.md). --set passes an impactdem parameter to its
# runs and to params.ini, from which the LAMMPS model takes k, gamma, dt,
# gravity, the skin, the slab factor, the Poisson ratio and
# friction.damping_ratio; a key LAMMPS's model does not read (the stiffness
# model, clamp_attraction) would differ between the codes: leave those.
# --threads lists the thread counts of impactdem and the rank counts of
# LAMMPS to run (default both 1 and 2).
set -eu

GRAINS=20000
STEPS=2000
REPEAT=3
IMPACT_MS=5
VI=1.0
MU=0
DT_SET=""
SETS=""
PERTURB=0
REST=1
THREADS="1 2"
HERE=$(cd "$(dirname "$0")" && pwd)
IMPACTDEM=${IMPACTDEM:-$HERE/../../build/impactdem}
WORK=${WORK:-${TMPDIR:-/tmp}/impactdem-lammps}

while [ $# -gt 0 ]; do
    case "$1" in
        --grains) GRAINS=$2; shift 2 ;;
        --steps) STEPS=$2; shift 2 ;;
        --repeat) REPEAT=$2; shift 2 ;;
        --impact-ms) IMPACT_MS=$2; shift 2 ;;
        --vi) VI=$2; shift 2 ;;
        --mu) MU=$2; shift 2 ;;
        --dt) DT_SET=$2; shift 2 ;;
        --set) SETS="$SETS --set $2"; shift 2 ;;
        --perturb) PERTURB=$2; shift 2 ;;
        --threads) THREADS=$2; shift 2 ;;
        --no-impact) IMPACT_MS=0; shift ;;
        --no-rest) REST=0; shift ;;
        --impactdem) IMPACTDEM=$2; shift 2 ;;
        --work) WORK=$2; shift 2 ;;
        -h|--help) sed -n '2,43p' "$0"; exit 0 ;;
        *) echo "compare.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
    esac
done

die() { echo "compare.sh: $*" >&2; exit 1; }
[ -x "$IMPACTDEM" ] || die "no impactdem at '$IMPACTDEM' (build it, or pass --impactdem PATH)"
if ! command -v lmp >/dev/null 2>&1; then
    if [ "$(id -u)" = 0 ]; then
        echo "compare.sh: installing LAMMPS from Debian (apt-get install lammps)" >&2
        DEBIAN_FRONTEND=noninteractive apt-get install -y lammps >&2 || die "apt-get install lammps failed"
    else
        die "LAMMPS is missing: sudo apt-get install lammps"
    fi
fi
command -v mpirun >/dev/null 2>&1 || die "mpirun is missing: apt-get install openmpi-bin"
mkdir -p "$WORK"
cd "$WORK"

median() { sort -g | awk '{ v[NR] = $1 } END { if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

# ---------------------------------------------------------------- the bed
# impactdem bench prepares and caches a settled bed of N grains (2:1 box)
"$IMPACTDEM" bench --grains "$GRAINS" --steps 1 --repeat 1 --threads 1 --cache "$WORK" --quiet >/dev/null \
    || die "impactdem could not prepare the bed"
BED=$(ls "$WORK"/impactdem-bench-"$GRAINS"-seed*.h5 | head -n 1)
"$IMPACTDEM" export "$BED" --lammps bed.data --quiet || die "export failed"
# shellcheck disable=SC2086
"$IMPACTDEM" config $SETS > params.ini || die "impactdem config refused the --set values"
param() { awk -F' = ' -v k="$1" '$1 == k { print $2; exit }' params.ini; }
# a key that more sections have (model: mass and friction)
param_in() { awk -F' = ' -v s="[$1]" -v k="$2" '$0 == s { on = 1; next } /^\[/ { on = 0 } on && $1 == k { print $2; exit }' params.ini; }
DG=$(param grain_diameter)
RHO=$(param grain_density)
EST=$(param effective_modulus)
KSET=$(param k)
GAMMA=$(param gamma)
DT=${DT_SET:-$(param dt)}
G=$(param gravity)
SKIN=$(awk -v s="$(param skin)" -v d="$DG" 'BEGIN { printf "%.17g", s * d }')
SLAB=$(param slab_factor)
MODEL=$(param_in mass model)
[ "$MODEL" = slab ] || die "this comparison assumes mass.model = slab (the default)"
# k_n = k_ref / sqrt(R_ref), R_ref = d_g / 4; k_ref = (2/3) E* sqrt(2 d_g) unless set
KN=$(awk -v k="$KSET" -v e="$EST" -v d="$DG" 'BEGIN { if (k == 0) k = 2.0 / 3.0 * e * sqrt(2 * d); printf "%.17g", k / sqrt(d / 4) }')
WIDTH=$(awk '/xlo xhi/ { print $2; exit }' bed.data)
TOP=$(awk '/ylo yhi/ { print $2; exit }' bed.data)
N=$(awk '/ atoms$/ { print $1; exit }' bed.data)

TANGENTIAL="tangential linear_nohistory 0 0"
INTEGRATE="nve/sphere"
IDM_FRICTION=""
if awk -v m="$MU" 'BEGIN { exit !(m > 0) }'; then
    NU=$(param poisson_ratio)
    XT=$(param damping_ratio)
    [ "$(param_in friction model)" = mindlin ] || die "--mu compares the Mindlin spring: friction.model must be mindlin"
    [ "$(param mu_roll)" = 0 ] || die "--mu compares sliding friction alone: friction.mu_roll must be 0"
    KT=$(awk -v k="$KN" -v nu="$NU" 'BEGIN { printf "%.17g", 3 * (1 - nu) / (2 - nu) * k }')
    TANGENTIAL="tangential mindlin $KT $XT $MU"
    INTEGRATE="nve/sphere disc"
    # LAMMPS's rules for a new contact's history (a whole step) and a slip
    # (Luding's reset); --set friction.interpolate_start=true and
    # friction.reset_with_dashpot=false, given after, compare impactdem's defaults
    IDM_FRICTION="--set friction.mu=$MU --set rotation.inertia=disc --set friction.interpolate_start=false"
    IDM_FRICTION="$IDM_FRICTION --set friction.reset_with_dashpot=true"
fi

cat > model.in <<EOF
# the dissipative Hertz contact of impactdem (see compare.sh), friction mu = $MU
pair_style granular
pair_coeff * * hertz $KN $GAMMA $TANGENTIAL damping velocity
fix walls_x all wall/gran granular hertz $KN $GAMMA $TANGENTIAL damping velocity xplane 0 $WIDTH
fix walls_y all wall/gran granular hertz $KN $GAMMA $TANGENTIAL damping velocity yplane 0 NULL
fix gravity all gravity $G vector 0 -1 0
fix integrate all $INTEGRATE
fix plane all enforce2d
comm_modify vel yes
timestep $DT
EOF

# ------------------------------------------------------- cost at rest
cat > rest.in <<EOF
units si
dimension 2
atom_style sphere
boundary f f p
atom_modify map array
read_data bed.data
neighbor $SKIN bin
neigh_modify delay 0 every 1 check yes
include model.in
thermo 0
run 10
run $STEPS
EOF

lammps_rest() { # ranks
    out=lammps_rest_np$1.log
    if [ "$1" = 1 ]; then lmp -in rest.in -log "$out" -screen none
    else mpirun --allow-run-as-root --oversubscribe -np "$1" lmp -in rest.in -log "$out" -screen none; fi \
        >/dev/null 2>&1 || die "LAMMPS failed, see $WORK/$out"
    # the last "Loop time" is the timed run
    awk -v s="$STEPS" '/^Loop time of/ { t = $4; n = $(NF-1) } END { printf "%.6g\n", 1e9 * t / (s * n) }' "$out"
}
impactdem_rest() { # threads
    # shellcheck disable=SC2086
    "$IMPACTDEM" bench --bed "$BED" --steps "$STEPS" --repeat 1 --threads "$1" --quiet --friction "$MU" $IDM_FRICTION $SETS \
        | awk '/^PERF/ { for (i = 1; i <= NF; i++) if ($i ~ /^ns_per_particle_step=/) { sub(/.*=/, "", $i); print $i } }'
}

echo "bed: $N grains, $WIDTH m wide ($BED); $STEPS steps at dt = $DT s, $REPEAT repetitions, interleaved"
if [ "$REST" = 1 ]; then
    : > rest.txt
    k=1
    while [ "$k" -le "$REPEAT" ]; do
        for code in impactdem lammps; do
            for t in $THREADS; do
                if [ "$code" = impactdem ]; then v=$(impactdem_rest "$t"); else v=$(lammps_rest "$t"); fi
                echo "$code $t $v" >> rest.txt
                echo "  repetition $k: $code on $t $( [ "$code" = impactdem ] && echo threads || echo ranks): $v ns per particle-step" >&2
            done
        done
        k=$((k + 1))
    done
    stat_of() { awk -v c="$1" -v p="$2" '$1 == c && $2 == p { print $3 }' rest.txt | median; }
    range_of() { awk -v c="$1" -v p="$2" '$1 == c && $2 == p { print $3 }' rest.txt | sort -g | awk 'NR == 1 { lo = $1 } { hi = $1 } END { printf "%s-%s", lo, hi }'; }
    echo
    echo "cost at rest, ns per particle-step (median, min-max over $REPEAT):"
    perf="PERF_LAMMPS grains=$N steps=$STEPS"
    for t in $THREADS; do
        I=$(stat_of impactdem "$t"); L=$(stat_of lammps "$t")
        printf "  %-28s %10s  (%s)\n" "impactdem, $t threads" "$I" "$(range_of impactdem "$t")"
        printf "  %-28s %10s  (%s)\n" "LAMMPS, $t MPI ranks" "$L" "$(range_of lammps "$t")"
        awk -v i="$I" -v l="$L" -v t="$t" 'BEGIN { printf "  LAMMPS %s ranks / impactdem %s threads: %.1fx\n", t, t, l / i }'
        perf="$perf impactdem_${t}t=$I lammps_${t}r=$L"
    done
    echo "$perf"
fi
[ "$IMPACT_MS" = 0 ] && exit 0

# ------------------------------------------------------- an impact
D=$(awk -v d="$DG" 'BEGIN { printf "%.17g", 30 * d }')
R=$(awk -v d="$D" 'BEGIN { printf "%.17g", d / 2 }')
X0=$(awk -v w="$WIDTH" 'BEGIN { printf "%.17g", w / 2 }')
GAP=$(awk -v d="$DG" 'BEGIN { printf "%.17g", 0.5 * d }')
# impactdem's start, recomputed here: 0.5 d_g above the first grain the
# sphere would touch falling vertically at x0, thrown at sqrt(vi^2 - 2 g gap)
YTOUCH=$(awk -v x0="$X0" -v R="$R" '/^Atoms/ { on = 1; next } /^Velocities/ { on = 0 }
    on && NF == 7 { r = $3 / 2; dx = $5 - x0; if (dx < 0) dx = -dx
        if (dx < R + r) { y = $6 + sqrt((R + r) ^ 2 - dx ^ 2); if (y > best) best = y } }
    END { printf "%.17g", best }' bed.data)
SURFACE=$("$IMPACTDEM" inspect "$BED" --json | tr ',' '\n' | awk -F: '/"surface_y"/ { print $2; exit }')
YSTART=$(awk -v y="$YTOUCH" -v h="$GAP" 'BEGIN { printf "%.17g", y + h }')
# the slab mass of the projectile, given to LAMMPS as a sphere density
PDENS=$(awk -v rho="$RHO" -v d="$D" -v s="$SLAB" -v dg="$DG" 'BEGIN { pi = atan2(0, -1)
    m = rho * pi * d * d / 4 * s * dg; printf "%.17g", m / (pi * d ^ 3 / 6) }')
EVERY=$(awk -v dt="$DT" 'BEGIN { printf "%d", 1e-5 / dt + 0.5 }')
YMAX=$(awk -v t="$TOP" -v y="$YSTART" -v d="$D" 'BEGIN { m = y + d; printf "%.17g", (m > t ? m : t) }')
# impactdem's run in folder impactdem_impact_$2 at impact speed $1: for $3 ms
# after the first contact (its stop rule held off), or with $3 empty until
# its stop rule ends it (impact.stop_hold after the deepest point, below
# impact.stop_speed); z(t) (t in ms from the first contact, z in m: the
# sphere bottom's depth below the surface) into z_impactdem_$2.txt.
impactdem_impact() { # vi tag ms
    rm -rf "impactdem_impact_$2"
    hold=""
    if [ -n "$3" ]; then
        s=$(awk -v t="$3" 'BEGIN { printf "%.9g", t * 1e-3 }')
        hold="--set impact.max_time=$s --set impact.stop_hold=$s"
    fi
    t0=$(date +%s.%N)
    # shellcheck disable=SC2086
    "$IMPACTDEM" impact --bed "$BED" --d "$D" --rho-ratio 1 --vi "$1" --out "impactdem_impact_$2" --threads 1 \
        --quiet --set integration.dt="$DT" $hold $IDM_FRICTION $SETS >/dev/null || die "impactdem impact failed (run $2)"
    t1=$(date +%s.%N)
    awk -F, 'NR > 1 { printf "%.6f %.9e\n", $1 * 1e3, $2 }' "impactdem_impact_$2/series.csv" > "z_impactdem_$2.txt"
    awk -v a="$t0" -v b="$t1" -v tag="$2" 'BEGIN { printf "  run %s: impactdem %.1f s wall (output included)\n", tag, b - a }'
}

# LAMMPS's run at impact speed $1 for $3 ms after the first contact, z(t)
# into z_lammps_$2.txt on impactdem's times (multiples of 0.01 ms from the
# contact)
lammps_impact() { # vi tag ms
    vs=$(awk -v v="$1" -v g="$G" -v h="$GAP" 'BEGIN { printf "%.17g", sqrt(v * v - 2 * g * h) }')
    # the first contact: impactdem's, where its z(t) starts (the same start and
    # fall in both codes, so both are compared at the same time from the
    # start; the fall's own time to the grain found above, (v - vs)/g, misses
    # it by that grain's settling during the fall)
    zc=$(awk -F: '/"z_contact"/ { gsub(/[ \t,]/, "", $2); print $2; exit }' "impactdem_impact_$2/summary.json")
    tc=$(awk -v s="$vs" -v g="$G" -v y0="$YSTART" -v sy="$SURFACE" -v R="$R" -v zc="$zc" \
        'BEGIN { h = y0 - (sy - zc + R); printf "%.17g", (-s + sqrt(s * s + 2 * g * h)) / g }')
    # 0.1 ms past the end, so that its rows reach impactdem's last one
    steps=$(awk -v t="$3" -v c="$tc" -v dt="$DT" 'BEGIN { printf "%d", ((t + 0.1) * 1e-3 + c) / dt + 0.5 }')
    sed -e "s/@VSTART@/$vs/" -e "s/@STEPS@/$steps/" -e "s/@TAG@/$2/" impact.in.template > "impact_$2.in"
    t0=$(date +%s.%N)
    lmp -in "impact_$2.in" -log "lammps_impact_$2.log" -screen none >/dev/null 2>&1 \
        || die "LAMMPS impact failed, see $WORK/lammps_impact_$2.log"
    t1=$(date +%s.%N)
    awk -v a="$t0" -v b="$t1" -v n="$((N + 1))" -v s="$steps" -v tag="$2" 'BEGIN {
        printf "  run %s: LAMMPS %.1f s wall, %.3g ns per particle-step\n", tag, b - a, 1e9 * (b - a) / (n * s) }'
    # LAMMPS's rows, shifted to the first contact, interpolated linearly onto
    # impactdem's times: compared at rows 1.2 us apart, z would differ by
    # 1e-6 m at 1 m/s from that alone
    awk -v sy="$SURFACE" -v R="$R" -v tc="$tc" 'NR > 1 && $1 !~ /#/ { n++; t[n] = ($1 - tc) * 1e3; z[n] = sy - ($2 - R) }
        END { j = int(t[1] * 100); if (j < t[1] * 100) j++
              for (i = 1; i < n; i++) for (; j / 100 <= t[i + 1] && j / 100 >= t[i]; j++)
                  printf "%.6f %.9e\n", j / 100, z[i] + (z[i + 1] - z[i]) * (j / 100 - t[i]) / (t[i + 1] - t[i]) }' \
        "lammps_impact_$2.txt" > "z_lammps_$2.txt"
}

# the top shrink-wraps (at least YMAX): grains a frictional impact throws
# above the box are kept, as impactdem's open top keeps them
cat > impact.in.template <<EOF
units si
dimension 2
atom_style sphere
boundary f fm p
atom_modify map array
read_data bed.data extra/atom/types 1
change_box all y final 0 $YMAX
create_atoms 2 single $X0 $YSTART 0
set type 2 diameter $D
set type 2 density $PDENS
velocity all set NULL NULL 0
group projectile type 2
velocity projectile set 0 -@VSTART@ 0
neighbor $SKIN multi
neigh_modify delay 0 every 1 check yes
comm_modify mode multi vel yes
include model.in
variable t equal time
variable py equal y[$((N + 1))]
fix track all print $EVERY "\${t} \${py}" file lammps_impact_@TAG@.txt screen no
thermo 0
run @STEPS@
EOF

rm -f z_impactdem_*.txt z_lammps_*.txt lammps_impact_*.txt
echo
if [ "$IMPACT_MS" = whole ]; then
    echo "impact: d = 30 d_g, rho = rho_g, v_i = $VI m/s, a whole run (impactdem's stop rule sets the length), 1 core each"
    impactdem_impact "$VI" 0 ""
    IMPACT_MS=$(awk 'END { printf "%.2f", $1 }' z_impactdem_0.txt)
    echo "  impactdem's stop rule ended its run at $IMPACT_MS ms: every other run lasts as long"
else
    echo "impact: d = 30 d_g, rho = rho_g, v_i = $VI m/s, $IMPACT_MS ms after contact, 1 core each"
    impactdem_impact "$VI" 0 "$IMPACT_MS"
fi
lammps_impact "$VI" 0 "$IMPACT_MS"
k=1
while [ "$k" -le "$PERTURB" ]; do # the same impact at v_i (1 + k 1e-12): how far chaos alone takes z(t)
    vk=$(awk -v v="$VI" -v k="$k" 'BEGIN { printf "%.17g", v * (1 + k * 1e-12) }')
    impactdem_impact "$vk" "$k" "$IMPACT_MS"
    lammps_impact "$vk" "$k" "$IMPACT_MS"
    k=$((k + 1))
done

# Row by row (t >= 0.2 ms, up to impactdem's last row): the codes'
# difference |z_i - z_L| of the unperturbed runs, and each code's spread,
# the largest |z_k - z_0| over its perturbed runs (what chaos alone gives;
# 0 without --perturb), each relative to the depth reached since the first
# contact, z_L(t) - z_L(0) (z itself starts below 0: the surface is the
# grains' mean top, the sphere touches the highest). compare_rows.txt holds
# them all: t (ms), z impactdem, z LAMMPS (m), the difference, the spreads.
for f in z_impactdem_*.txt z_lammps_*.txt; do awk -v f="$f" '{ print f, $1, $2 }' "$f"; done | awk -v ms="$IMPACT_MS" '
    { k = sprintf("%.2f", $2); z[$1, k] = $3; files[$1] = 1; if (!(k in seen)) { seen[k] = 1; key[++n] = k } }
    END {
        z0 = z["z_lammps_0.txt", "0.00"]
        for (r = 1; r <= n; r++) {
            k = key[r]
            if (k + 0 < 0.2 || k + 0 > ms + 1e-9) continue
            if (!(("z_impactdem_0.txt", k) in z) || !(("z_lammps_0.txt", k) in z)) continue
            zi = z["z_impactdem_0.txt", k]; zl = z["z_lammps_0.txt", k]; h = zl - z0; si = 0; sl = 0
            for (f in files) {
                if (!((f, k) in z) || f ~ /_0\.txt$/) continue
                d = (z[f, k] - (f ~ /impactdem/ ? zi : zl)) / h
                if (d < 0) d = -d
                if (f ~ /impactdem/) { if (d > si) si = d } else if (d > sl) sl = d
            }
            d = (zi - zl) / h; if (d < 0) d = -d
            printf "%s %.9e %.9e %.6e %.6e %.6e\n", k, zi, zl, d, si, sl
        }
    }' | sort -g > compare_rows.txt
echo "  t (ms)   z impactdem (mm)   z LAMMPS (mm)   |dz|/h codes   spread impactdem   spread LAMMPS"
awk -v ms="$IMPACT_MS" 'BEGIN { split("0.25 0.5 1 1.5 2 3 5 7.5 10 15 20 30 50 75 100 150 200 300 500", w, " ")
        for (i in w) want[sprintf("%.2f", w[i])] = 1
        for (i = 1; i <= 10; i++) want[sprintf("%.2f", i * ms / 10)] = 1 }
    ($1 in want) { printf "  %7.2f %14.4f %16.4f %14.2e %18.2e %15.2e\n", $1, 1e3 * $2, 1e3 * $3, $4, $5, $6 }' compare_rows.txt
# the first time each of the three passes 1e-3 (and 1e-2)
awk -v K="$PERTURB" 'function first(c) { return c == "" ? "never" : c " ms" }
    { for (j = 4; j <= 6; j++) { if ($j > 1e-3 && a[j] == "") a[j] = $1; if ($j > 1e-2 && b[j] == "") b[j] = $1 } }
    END { printf "  first above 1e-3 (1e-2): codes %s (%s)", first(a[4]), first(b[4])
          if (K > 0) printf ", impactdem against itself %s (%s), LAMMPS against itself %s (%s)",
                            first(a[5]), first(b[5]), first(a[6]), first(b[6])
          printf "\n" }' compare_rows.txt
# delta (the largest depth) and t_s (its time) of each run; each code's
# mean and standard deviation over its runs
echo "  delta and t_s, the largest depth and its time over $IMPACT_MS ms:"
for f in z_impactdem_*.txt z_lammps_*.txt; do
    awk -v f="$f" -v ms="$IMPACT_MS" 'BEGIN { zm = -1e30 } $1 >= 0 && $1 <= ms + 1e-9 && $2 > zm { zm = $2; tm = $1 }
        END { c = f ~ /impactdem/ ? "impactdem" : "LAMMPS"; k = f; sub(/.*_/, "", k); sub(/\.txt$/, "", k)
              print c, k, zm, tm }' "$f"
done | sort -k1,1 -k2,2n > compare_delta.txt
awk '{ printf "    %-9s run %s: delta = %.4f mm, t_s = %.3f ms\n", $1, $2, 1e3 * $3, $4 }' compare_delta.txt
awk '{ n[$1]++; s[$1] += $3; q[$1] += $3 * $3; t[$1] += $4; u[$1] += $4 * $4 }
    END { for (c in n) { m = s[c] / n[c]; v = n[c] > 1 ? (q[c] - n[c] * m * m) / (n[c] - 1) : 0
              mt = t[c] / n[c]; vt = n[c] > 1 ? (u[c] - n[c] * mt * mt) / (n[c] - 1) : 0
              printf "    %-9s mean of %d: delta = %.4f mm (sd %.2g), t_s = %.3f ms (sd %.2g)\n", c, n[c], 1e3 * m,
                     1e3 * sqrt(v > 0 ? v : 0), mt, sqrt(vt > 0 ? vt : 0) } }' compare_delta.txt
echo "files in $WORK"
