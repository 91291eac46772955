#!/bin/bash
# Cost of the saturated quick undrained example against the dry one (issue 13's budget):
# the shearing stage to eamax (default 5 %) on 2 ranks, dry (in.triaxial_undrained, dense)
# and saturated (in.triaxial_undrained_saturated from its consolidated restart) at coupling
# intervals EVERY..., alternated REPEATS times; LAMMPS's Loop time of the shearing run.
# WALLSOLIDS (environment, default "auto", the input's default): the -var wallsolid values
# of the saturated runs, each run at every EVERY (e.g. WALLSOLIDS="0 auto").
# Usage: source build/env.sh; [WALLSOLIDS="0 auto"] bash bench/saturated_cost.sh [WORKDIR] [REPEATS] [EVERY...]
set -euo pipefail
HERE=$(cd "$(dirname "$0")/.." && pwd)
W=${1:-/tmp/saturated_cost}; R=${2:-2}; shift 2 || true
EVERY=${*:-1 20}
EX=$HERE/examples/triaxial_undrained
mkdir -p "$W" && cd "$W"
cp "$EX"/in.triaxial_undrained "$EX"/in.triaxial_undrained_saturated "$EX"/sph_fill.py .
args=$(python -m demsph.specimen --n 200 --out data.specimen | tail -1 | sed 's/^lmp //')
run() { mpirun -np 2 -x LAMMPS_PLUGIN_PATH -x LAMMPS_POTENTIALS -x PYTHONPATH lmp "$@" > /dev/null; }
# shellcheck disable=SC2086
[ -f consolidated_sat.restart ] || run -in in.triaxial_undrained_saturated $args -var stop12 yes -log log.prep
shear() { awk '/^Loop time/ {t=$4; n=$9} END {printf "%.2f s / %d steps = %.3f ms/step", t, n, 1000*t/n}' "$1"; }
for r in $(seq "$R"); do
  # shellcheck disable=SC2086
  run -in in.triaxial_undrained $args -var prep grain_dense -var eamax 0.05 -var out dry.txt -log log.dry
  echo "repeat $r dry: $(shear log.dry)"
  for ws in ${WALLSOLIDS:-auto}; do
    for e in $EVERY; do
      # shellcheck disable=SC2086
      run -in in.triaxial_undrained_saturated $args -var dx 5.36e-3 -var layers 3 -var nsat 3000 -var eamax 0.05 \
          -var skip12 yes -var every "$e" -var wallsolid "$ws" -var out sat$e.txt -log log.sat$e
      echo "repeat $r saturated every $e wallsolid $ws: $(shear log.sat$e)"
    done
  done
done
