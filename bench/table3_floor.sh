#!/bin/bash
# The floor of issue 13's cost budget: what LAMMPS charges for carrying the pore fluid's atoms
# through the Table-3 shearing before any SPH is computed.  From the consolidated restart of
# bench/table3_cost.sh (the same WORKDIR), for NSTEPS shearing steps on 2 ranks, alternated
# REPEATS times:
#   dry    the dry undrained shearing (bench/in.dry_undrained_restart), skin 0.5 mm;
#   floor  the saturated input (in.triaxial_undrained_saturated -var skip12 yes, the README's
#          Table-3 fluid: 1248 fluid + 3492 boundary atoms) with pair sph/porous replaced by
#          pair zero at the same cutoff 2h = 13.94 mm and without fix sph/drag, set_sph and
#          fix membrane/boundary: the fluid and boundary atoms are created, sorted, exchanged,
#          communicated as ghosts, binned into the neighbour lists and integrated (fix nve),
#          but no force is computed on them (they stay at rest);
#          at the saturated input's skin of 1 mm and at the dry one's 0.5 mm;
#   sat    the saturated run itself (wallsolid auto, every auto), skin 1 mm.
# Prints LAMMPS's Loop time and breakdown and each run's ratio to the dry one.
# Usage: source build/env.sh; bash bench/table3_floor.sh [WORKDIR] [REPEATS] [NSTEPS]
set -euo pipefail
HERE=$(cd "$(dirname "$0")/.." && pwd)
W=${1:-/tmp/table3_cost}; R=${2:-2}; N=${3:-20000}
# shellcheck source=bench/table3_common.sh
source "$HERE/bench/table3_common.sh"
# the floor input: every replaced line must be found (an edit of the example fails here loudly)
python3 - <<'EOF'
s = open("in.triaxial_undrained_saturated").read()
rep = [
    ("                sph/porous h ${h} rho0 1000 c0 ${c0} mu ${mu} alpha ${aart} pback ${pback} wall extrapolate porosity ${porosity} wallsolid ${wsolid} every ${nevery}",
     "                zero $(2*v_h)"),
    ("pair_coeff      * * sph/porous solid none fluid boundary",
     "pair_coeff      1 3*4 zero\npair_coeff      3*4 3*4 zero\npair_coeff      2 3*4 none"),
    ("set_sph         fluid saturate density 1000\n", ""),
    ("fix             drag grains sph/drag mu ${mu}\n", ""),
    ("fix             mbnd bnd membrane/boundary membrane mb walls bot top contain fluid ${mbopen}\n", ""),
    ("compute         rhof fluid reduce ave v_rb\n", ""),
    ("compute         pfm fluid reduce ave v_pf\n", ""),
    ("compute         ptb fluid reduce sum v_ptop v_mtop v_pbot v_mbot\n", ""),
    (", fluid density $(c_rhof:%.6g), mean EOS pressure $(c_pfm:%.5g) Pa", ""),
    ("thermo_style    custom step time v_H v_V v_n v_q v_sr c_kef c_rhof c_pfm v_dptb ke",
     "thermo_style    custom step time v_H v_V v_n v_q v_sr c_kef ke"),
    ("thermo_style    custom step time v_H v_V v_u v_verr v_qu v_ppu v_eau v_evu v_esc c_kef c_rhof v_pmean v_dptb ke",
     "thermo_style    custom step time v_H v_V v_u v_verr v_qu v_ppu v_eau v_evu v_esc c_kef ke"),
    ('$(v_pmean:%.6g) $(v_dptb:%.6g) $(f_mbnd)"', '"'),
]
for a, b in rep:
    assert a in s, "bench/table3_floor.sh: not found in the example input: " + a[:70]
    s = s.replace(a, b)
open("in.floor", "w").write(s)
EOF
SAT="$T3 -var skip12 yes -var dx 5.36e-3 -var layers 3 -var nsat 3000 -var Rbox 0.05 -var nload $N"
for r in $(seq "$R"); do
  # shellcheck disable=SC2086
  run -in in.dry_undrained_restart $T3 -var nshear "$N" -var out dry.txt -log log.dry
  d=$(loop log.dry)
  echo "repeat $r: dry $d s ($(parts log.dry))"
  for s in 1e-3 0.5e-3; do
    # shellcheck disable=SC2086
    run -in in.floor $SAT -var field no -var skin $s -var out floor.txt -log log.floor
    f=$(loop log.floor)
    echo "repeat $r: floor, skin $s: $f s ($(parts log.floor)): ratio $(awk -v a="$f" -v b="$d" 'BEGIN {printf "%.3f", a/b}')"
  done
  # shellcheck disable=SC2086
  run -in in.triaxial_undrained_saturated $SAT -var out sat.txt -log log.sat
  s=$(loop log.sat)
  echo "repeat $r: saturated (wallsolid auto, every auto, skin 1e-3): $s s ($(parts log.sat)): ratio $(awk -v a="$s" -v b="$d" 'BEGIN {printf "%.3f", a/b}')"
done
