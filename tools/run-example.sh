#!/usr/bin/env bash
# Set up (idempotent, cached) and run an example on 2 MPI ranks (DEMSPH_NP to change).
#   bash tools/run-example.sh              undrained triaxial tests, dense and loose
#                                          (examples/triaxial_undrained, ~3 minutes), then
#                                          their plots and summary.json (demsph.plots) into
#                                          examples/triaxial_undrained/plots
#   bash tools/run-example.sh undrained    the same
#   bash tools/run-example.sh triaxial     drained triaxial tests, dense and loose
#                                          (examples/triaxial_drained, ~1 minute), plots
#                                          into examples/triaxial_drained/plots
#   bash tools/run-example.sh deposition   clump deposition (examples/clump_deposition)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$here/tools/setup.sh"
# shellcheck disable=SC1091
source "$here/build/env.sh"
np=${DEMSPH_NP:-2}
run() { mpirun -np "$np" -x LAMMPS_PLUGIN_PATH -x LAMMPS_POTENTIALS -x LD_LIBRARY_PATH lmp "$@"; }
case "${1:-undrained}" in
  deposition)
    cd "$here/examples/clump_deposition"
    run -in in.clump_deposition -log log.lammps ;;
  triaxial)
    cd "$here/examples/triaxial_drained"
    args=$(python -m demsph.specimen --n 200 --out data.specimen | tail -1 | sed 's/^lmp //')
    for prep in grain_dense grain_loose; do
      name=$([ "$prep" = grain_dense ] && echo dense || echo loose)
      # shellcheck disable=SC2086
      run -in in.triaxial_drained $args -var prep "$prep" -var out "$name.txt" -log "log.$name"
    done
    python -m demsph.plots dense.txt loose.txt --out plots
    echo "results: examples/triaxial_drained/dense.txt and loose.txt, plots/" ;;
  undrained)
    cd "$here/examples/triaxial_undrained"
    args=$(python -m demsph.specimen --n 200 --out data.specimen | tail -1 | sed 's/^lmp //')
    for prep in grain_dense grain_loose; do
      name=$([ "$prep" = grain_dense ] && echo dense || echo loose)
      # shellcheck disable=SC2086
      run -in in.triaxial_undrained $args -var prep "$prep" -var out "$name.txt" -log "log.$name"
    done
    python -m demsph.plots dense.txt loose.txt --out plots
    echo "results: examples/triaxial_undrained/dense.txt and loose.txt, plots/ (PNG, summary.json)" ;;
  *) echo "usage: $0 [undrained|triaxial|deposition]" >&2; exit 2 ;;
esac
