#!/bin/bash
# 1 -> 2 rank efficiency of the Table-3 shearing (after_rare.lmp: fix membrane, two fix
# wall/clump, compute triaxial, outputs every 500 steps), alternated runs, for the comm
# cutoff of the examples (8e-3) and LAMMPS's default (none: the neighbor cutoff, 5.9e-3).  Needs the state of run.sh step 1
# (bench.data and H in WORKDIR: run `bash run.sh WORKDIR` once, or set PREP=1 here).
# Usage: source build/env.sh; bash bench/membrane_parts/scaling.sh [WORKDIR] [REPEATS] [CUTOFFS...]
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
W=${1:-/tmp/membrane_parts_bench}; R=${2:-3}; shift 2 || true
CUTS=${*:-8e-3 none}
cd "$W"
cp "$HERE"/*.lmp .
H=$(python3 -c "
l=open('bench.data').read().split('\n'); k=next(i for i,s in enumerate(l) if s.startswith('Atoms'))
z=[]
for s in l[k+2:]:
    if not s.strip(): break
    w=s.split(); z.append(float(w[6])) if w[1]=='2' else None
print(repr(max(z)))")
for c in $CUTS; do
  if [ "$c" = none ]; then new="comm_modify     vel yes"; else new="comm_modify     vel yes cutoff $c"; fi
  sed "s/comm_modify     vel yes cutoff 8e-3/$new/" common.lmp > common_$c.lmp
  sed "s/include         common.lmp/include         common_$c.lmp/" after_rare.lmp > scal_$c.lmp
done
echo "| comm cutoff | 1 rank loop (s) | 2 ranks loop (s) | efficiency T1/(2 T2) | thermo at 3000 (1 / 2 ranks) |"
echo "|---|---|---|---|---|"
for c in $CUTS; do
  t1s=(); t2s=()
  for r in $(seq "$R"); do
    lmp -in scal_$c.lmp -var H "$H" -var N 3000 -log log.s1.$c -nocite > /dev/null
    mpirun -np 2 -x LAMMPS_PLUGIN_PATH -x LAMMPS_POTENTIALS lmp -in scal_$c.lmp -var H "$H" -var N 3000 -log log.s2.$c -nocite > /dev/null
    t1s+=("$(awk '/^Loop time/ {print $4}' log.s1.$c)"); t2s+=("$(awk '/^Loop time/ {print $4}' log.s2.$c)")
  done
  th1=$(awk '/^ +3000 /' log.s1.$c | tail -1); th2=$(awk '/^ +3000 /' log.s2.$c | tail -1)
  python3 -c "
t1=[float(v) for v in '${t1s[*]}'.split()]; t2=[float(v) for v in '${t2s[*]}'.split()]
e=' / '.join(f'{a/(2*b)*100:.0f} %' for a,b in zip(t1,t2))
print(f\"| $c | {' / '.join(f'{v:.2f}' for v in t1)} | {' / '.join(f'{v:.2f}' for v in t2)} | {e} (best {min(t1)/(2*min(t2))*100:.0f} %) | $th1 / $th2 |\")"
done
