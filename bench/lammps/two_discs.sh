#!/bin/sh
# Two d_g discs meeting obliquely in LAMMPS and in `impactdem collide`, the
# frictional law alone: LAMMPS's `pair granular ... tangential mindlin`
# with the line compare.sh writes, `fix nve/sphere disc`, two atoms placed
# to touch in the middle of a step (as collide places them), no gravity;
# impactdem with LAMMPS's rules (friction.interpolate_start = false,
# friction.reset_with_dashpot = true). Each code's e_n and e_t are taken
# as collide takes them: the relative normal velocity and the slip of the
# contact point after, along the line of centres at the separation
# (LAMMPS's found from its own final state: the discs fly apart in straight
# lines), over those before. The numbers are those tests/test_friction.c
# holds impactdem to (docs/friction/lammps.md).
#
# usage: bench/lammps/two_discs.sh [--vn V] [--vt U] [--mu M] [--dt "1e-7 2.5e-8 5e-9"] [--impactdem PATH]
set -eu
VN=1
VT=0.1
MU=0.3
DTS="1e-7 2.5e-8 5e-9"
HERE=$(cd "$(dirname "$0")" && pwd)
IMPACTDEM=${IMPACTDEM:-$HERE/../../build/impactdem}
while [ $# -gt 0 ]; do
    case "$1" in
        --vn) VN=$2; shift 2 ;;
        --vt) VT=$2; shift 2 ;;
        --mu) MU=$2; shift 2 ;;
        --dt) DTS=$2; shift 2 ;;
        --impactdem) IMPACTDEM=$2; shift 2 ;;
        -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
        *) echo "two_discs.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
    esac
done
command -v lmp >/dev/null 2>&1 || { echo "two_discs.sh: LAMMPS is missing: apt-get install lammps" >&2; exit 1; }
[ -x "$IMPACTDEM" ] || { echo "two_discs.sh: no impactdem at '$IMPACTDEM'" >&2; exit 2; }
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
RULES="--set friction.interpolate_start=false --set friction.reset_with_dashpot=true --set rotation.inertia=disc"
# the material: impactdem's, and LAMMPS's constants from it as compare.sh derives them
"$IMPACTDEM" config >"$W/params.ini"
param() { awk -F' = ' -v s="[$1]" -v k="$2" '$0 == s { on = 1; next } /^\[/ { on = 0 } on && $1 == k { print $2; exit }' "$W/params.ini"; }
DG=$(param material grain_diameter)
RHO=$(param material grain_density)
GAMMA=$(param contact gamma)
NU=$(param material poisson_ratio)
XT=$(param friction damping_ratio)
[ "$(param mass model)" = slab ] || { echo "two_discs.sh: assumes mass.model = slab (a d_g disc then weighs a sphere)" >&2; exit 2; }
KREF=$("$IMPACTDEM" collide --vn "$VN" --mu "$MU" $RULES --json | awk -F'[:,]' '/"k_ref"/ { gsub(/[ \t]/, "", $2); print $2 }')
KN=$(awk -v k="$KREF" -v d="$DG" 'BEGIN { printf "%.17g", k / sqrt(d / 4) }')
KT=$(awk -v k="$KN" -v nu="$NU" 'BEGIN { printf "%.17g", 3 * (1 - nu) / (2 - nu) * k }')
echo "two discs of $DG m, $RHO kg/m^3: v_n $VN, v_t $VT m/s, mu $MU; k_n $KN, k_t $KT, gamma $GAMMA, x_t $XT"
echo "dt e_n_lammps e_n_impactdem e_t_lammps e_t_impactdem"
for DT in $DTS; do
    # grain 1 at the left moving right and down relative to grain 2, as collide sets them (t = (0, -1))
    cat >"$W/in" <<EOF
units si
dimension 2
atom_style sphere
atom_modify map array
boundary p p p
region box block -0.02 0.02 -0.02 0.02 -0.0005 0.0005
create_box 1 box
create_atoms 1 single 0 0 0
create_atoms 1 single $(awk -v d="$DG" -v v="$VN" -v t="$DT" 'BEGIN { printf "%.17g", d + 0.5 * v * t }') 0 0
set atom * diameter $DG
set atom * density $RHO
velocity all set 0 0 0
set atom 1 vx $(awk -v v="$VN" 'BEGIN { printf "%.17g", v / 2 }') vy $(awk -v v="$VT" 'BEGIN { printf "%.17g", -v / 2 }')
set atom 2 vx $(awk -v v="$VN" 'BEGIN { printf "%.17g", -v / 2 }') vy $(awk -v v="$VT" 'BEGIN { printf "%.17g", v / 2 }')
pair_style granular
pair_coeff * * hertz $KN $GAMMA tangential mindlin $KT $XT $MU damping velocity
comm_modify vel yes
neighbor $DG bin
fix 1 all nve/sphere disc
fix 2 all enforce2d
timestep $DT
run $(awk -v t="$DT" -v d="$DG" -v v="$VN" 'BEGIN { printf "%d", 0.02 * d / v / t + 0.5 }')
write_dump all custom $W/final.txt id x y vx vy omegaz modify sort id format float %.17g
EOF
    (cd "$W" && lmp -in in -log none -screen none >/dev/null 2>&1) || { echo "two_discs.sh: LAMMPS failed at dt $DT" >&2; exit 1; }
    lam=$(awk -v dg="$DG" -v vn="$VN" -v vt="$VT" '
        NF == 6 && $1 ~ /^[12]$/ { x[$1] = $2; y[$1] = $3; vx[$1] = $4; vy[$1] = $5; w[$1] = $6 }
        END {
            # back along the straight flight to the separation: |d - u s| = dg, d the centres, u the relative velocity
            dx = x[1] - x[2]; dy = y[1] - y[2]; ux = vx[1] - vx[2]; uy = vy[1] - vy[2]
            a = ux * ux + uy * uy; b = -2 * (dx * ux + dy * uy); c = dx * dx + dy * dy - dg * dg
            s = (-b - sqrt(b * b - 4 * a * c)) / (2 * a)
            if (s < 0) s = (-b + sqrt(b * b - 4 * a * c)) / (2 * a)
            # n from grain 2 to grain 1 there, t = z x n, as collide: slip = u . t - (r w1 + r w2)
            nx = dx - ux * s; ny = dy - uy * s; m = sqrt(nx * nx + ny * ny); nx /= m; ny /= m; tx = -ny; ty = nx
            vn1 = ux * nx + uy * ny; vt1 = ux * tx + uy * ty
            slip1 = vt1 - 0.5 * dg * (w[1] + w[2])
            printf "%.9f %.9f", -vn1 / (-vn), -slip1 / (vt) }' "$W/final.txt")
    idm=$("$IMPACTDEM" collide --vn "$VN" --vt "$VT" --mu "$MU" $RULES --set integration.dt="$DT" --json |
          awk -F'[:,]' '/"e_n"/ { gsub(/[ \t]/, "", $2); n = $2 } /"e_t"/ { gsub(/[ \t]/, "", $2); t = $2 }
                        END { printf "%.9f %.9f", n, t }')
    set -- $lam $idm
    echo "$DT $1 $3 $2 $4"
done
