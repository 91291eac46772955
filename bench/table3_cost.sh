#!/bin/bash
# Cost of the saturated Table-3 undrained test against the dry one (issue 13's budget: the
# saturated shearing step at most 1.2 times the dry one): from ONE consolidated restart of
# the Table-3 specimen (2106 clumps, in.triaxial_undrained_saturated -var stop12 yes), the
# dry undrained shearing (bench/in.dry_undrained_restart, stage 3 of in.triaxial_undrained)
# and the saturated one (in.triaxial_undrained_saturated -var skip12 yes, the README's
# Table-3 settings) for NSTEPS shearing steps each on 2 ranks, alternated REPEATS times;
# LAMMPS's Loop time and its breakdown of the shearing run, and the ratio.  Extra -var
# arguments go to the saturated runs (e.g. -var every 20).
# Usage: source build/env.sh; bash bench/table3_cost.sh [WORKDIR] [REPEATS] [NSTEPS] [-var NAME VALUE ...]
set -euo pipefail
HERE=$(cd "$(dirname "$0")/.." && pwd)
W=${1:-/tmp/table3_cost}; R=${2:-2}; N=${3:-20000}; shift 3 || shift $#
# shellcheck source=bench/table3_common.sh
source "$HERE/bench/table3_common.sh"
for r in $(seq "$R"); do
  # shellcheck disable=SC2086
  run -in in.dry_undrained_restart $T3 -var nshear "$N" -var out dry.txt -log log.dry
  # shellcheck disable=SC2086
  run -in in.triaxial_undrained_saturated $T3 -var skip12 yes -var dx 5.36e-3 -var layers 3 -var nsat 3000 \
      -var Rbox 0.05 -var nload "$N" -var out sat.txt "$@" -log log.sat
  d=$(loop log.dry); s=$(loop log.sat)
  echo "repeat $r: dry $d s ($(parts log.dry)), saturated $s s ($(parts log.sat)) for $N steps: ratio $(awk -v a="$s" -v b="$d" 'BEGIN {printf "%.2f", a/b}')"
done
grep "^coupling interval" log.sat | tail -1
