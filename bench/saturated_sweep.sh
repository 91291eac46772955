#!/bin/bash
# Error against run time of the saturated quick undrained test
# (examples/triaxial_undrained/in.triaxial_undrained_saturated): q and u at 2 % and 5 % axial
# strain over SPH resolution, time step and the boundary-boundary pair exclusion, with the wall
# time of the shearing loop.  Needs a consolidated restart of that input
# (-var stop12 yes) in $RESTART.  Summary: python bench/saturated_sweep.py DIR
# usage: [NP=ranks] bash bench/saturated_sweep.sh RESTART OUTDIR NAME "extra -var args" (NP default 2)
set -e
here=$(cd "$(dirname "$0")/.." && pwd)
restart=$(readlink -f "$1"); out=$2; name=$3; shift 3
mkdir -p "$out/$name"; cd "$out/$name"
cp "$restart" cons.restart
source "$here/build/env.sh"
start=$(date +%s)
mpirun -np "${NP:-2}" -x LAMMPS_PLUGIN_PATH -x LAMMPS_POTENTIALS -x PYTHONPATH lmp \
    -in "$here/examples/triaxial_undrained/in.triaxial_undrained_saturated" \
    -var skip12 yes -var restart cons.restart -var fill "$here/examples/triaxial_undrained/sph_fill.py" \
    -var nrow 28 -var ncol 45 -var first 201 -var H0 0.0484504615 -var nthermo 1000 \
    -var out sweep.txt -log log.sweep "$@" > screen.txt 2>&1
echo "$name wall $(( $(date +%s) - start )) s" | tee wall.txt
