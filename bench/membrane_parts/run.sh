#!/bin/bash
# Cost of the membrane parts on the Table-3 specimen, 1 rank (bench/RESULTS_membrane_parts.md).
# Usage: source build/env.sh; [BEFORE_PLUGIN=DIR] bash bench/membrane_parts/run.sh [WORKDIR]
# The before*.lmp inputs use fix membrane/wall, deleted after git commit fdc97a8: they run
# only with BEFORE_PLUGIN = the build directory of a checkout of fdc97a8 (its
# demsphplugin.so; e.g. git archive fdc97a8 | tar -x -C /tmp/old, then cmake as
# tools/setup.sh does), and are skipped otherwise.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
W=${1:-/tmp/membrane_parts_bench}
mkdir -p "$W" && cd "$W"
cp "$HERE"/*.lmp .
# 1) the Table-3 specimen, radius expansion and consolidation at 50 kPa with the example's
#    input (fix membrane/wall when measured; now the parts), shortened; its state as a data file
python -m demsph.specimen --n 2106 --radius 25e-3 --out data.table3
python3 - "$HERE/../../examples/triaxial_drained/in.triaxial_drained" <<'PY'
import sys
t = open(sys.argv[1]).read()
open('prep.lmp', 'w').write(t[:t.index('write_restart   consolidated.restart')] + 'write_data bench.data\n')
PY
mpirun -np 2 -x LAMMPS_PLUGIN_PATH -x LAMMPS_POTENTIALS lmp -in prep.lmp -var data data.table3 \
    -var nrow 72 -var ncol 89 -var first 2107 -var H0 0.12754584 -var nrelax 600 -var ncons 4000 \
    -var nfric 2000 -log log.prep -nocite > /dev/null
# the top row's height = the top platen
H=$(python3 -c "
l=open('bench.data').read().split('\n'); k=next(i for i,s in enumerate(l) if s.startswith('Atoms'))
z=[]
for s in l[k+2:]:
    if not s.strip(): break
    w=s.split(); z.append(float(w[6])) if w[1]=='2' else None
print(repr(max(z)))")
# 2) 3000 steps of drained shearing (top platen down at 0.05 m/s) or of the consolidation
#    servo, 1 rank, before (fix membrane/wall) and after (fix membrane + 2 fix wall/clump +
#    compute triaxial); perf shares per symbol
for c in before after before_rare after_rare before_servo after_servo; do
  if [[ $c == before* ]]; then
    if [ -z "${BEFORE_PLUGIN:-}" ]; then echo "$c: skipped (fix membrane/wall: set BEFORE_PLUGIN)"; continue; fi
    export LAMMPS_PLUGIN_PATH_RUN=$BEFORE_PLUGIN
  else
    export LAMMPS_PLUGIN_PATH_RUN=$LAMMPS_PLUGIN_PATH
  fi
  LAMMPS_PLUGIN_PATH=$LAMMPS_PLUGIN_PATH_RUN lmp -in $c.lmp -var H $H -var N 3000 -log log.$c -nocite > /dev/null
  LAMMPS_PLUGIN_PATH=$LAMMPS_PLUGIN_PATH_RUN perf record -F 2000 -g -o perf.$c.data lmp -in $c.lmp -var H $H \
    -var N 3000 -log log.perf.$c -nocite > /dev/null 2>&1
  perf report -i perf.$c.data --no-children --sort symbol --stdio 2>/dev/null | grep -E '^ +[0-9]+\.[0-9]+%' > report.$c.txt
  echo "$c: $(grep 'Loop time' log.$c)"
  grep -E 'Membrane|closest_image|grid_normal|Triaxial|WallClump' report.$c.txt | awk '{print "   ", $1, $3}'
done
