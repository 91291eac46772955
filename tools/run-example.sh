#!/usr/bin/env bash
# Set up (idempotent, cached) and run the main example on 2 MPI ranks (DEMSPH_NP to change).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$here/tools/setup.sh"
# shellcheck disable=SC1091
source "$here/build/env.sh"
np=${DEMSPH_NP:-2}
cd "$here/examples/clump_deposition"
exec mpirun -np "$np" -x LAMMPS_PLUGIN_PATH -x LAMMPS_POTENTIALS -x LD_LIBRARY_PATH \
  lmp -in in.clump_deposition -log log.lammps
