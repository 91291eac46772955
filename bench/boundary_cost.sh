#!/usr/bin/env bash
# What fix membrane/boundary costs: the same fluid-filled membrane (2808 fluid, 5142
# boundary, 1260 membrane atoms; fix membrane between two fix wall/clump planes) run with
# and without the boundary fix; the Modify time difference per step against the Pair time.
# Interleaved repeats, minimum times.
# Usage: source build/env.sh; bash bench/boundary_cost.sh [repeats] [ranks]
set -euo pipefail
cd "$(dirname "$0")"
rep=${1:-3}; np=${2:-1}
tmp=$(mktemp -d)
python3 - "$tmp" <<'PY'
import sys
sys.path.insert(0, "../tests")
from test_membrane import write_scene
from demsph.specimen import sph_particles, write_sph_particles
write_scene(sys.argv[1] + "/scene.data")
fl, vf, bd, vb = sph_particles(12.5e-3, 48e-3, 2e-3, layers=3)
write_sph_particles(sys.argv[1] + "/sph.data", fl, vf, bd, vb)
PY
declare -A pair modify loop
for b in yes no; do pair[$b]=1e9; modify[$b]=1e9; loop[$b]=1e9; done
for r in $(seq "$rep"); do
  for b in yes no; do
    out=$(mpirun -np "$np" -x LAMMPS_PLUGIN_PATH -x LAMMPS_POTENTIALS lmp -in in.boundary_cost.lmp \
          -var scene "$tmp/scene.data" -var sph "$tmp/sph.data" -var bnd $b -var n 300 -log none)
    p=$(echo "$out" | awk '/^Pair /{print $5}'); m=$(echo "$out" | awk '/^Modify /{print $5}')
    l=$(echo "$out" | awk '/^Loop time/{print $4}')
    pair[$b]=$(python3 -c "print(min(${pair[$b]},$p))"); modify[$b]=$(python3 -c "print(min(${modify[$b]},$m))")
    loop[$b]=$(python3 -c "print(min(${loop[$b]},$l))")
  done
done
python3 - "${loop[yes]}" "${loop[no]}" "${pair[yes]}" "${modify[yes]}" "${modify[no]}" "$np" <<'PY'
import sys
ly, ln, p, my, mn = map(float, sys.argv[1:6])
n = 300
d = (my - mn) / n * 1e3
print("| ranks | loop with / without (s, 300 steps) | Pair (s) | Modify with / without (s) | boundary cost per step (ms) | / Pair per step |")
print("|---|---|---|---|---|---|")
print(f"| {sys.argv[6]} | {ly:.3f} / {ln:.3f} | {p:.3f} | {my:.3f} / {mn:.3f} | {d:.3f} | {d / (p / n * 1e3):.3f} |")
PY
rm -rf "$tmp"
