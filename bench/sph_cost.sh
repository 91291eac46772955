#!/usr/bin/env bash
# Cost per particle-step of pair sph/porous vs LAMMPS's SPH package (sph/rhosum +
# sph/taitwater) on the same fluid block and neighbour count; interleaved repeats, min time.
# Usage: source build/env.sh; bash bench/sph_cost.sh [repeats]
set -euo pipefail
cd "$(dirname "$0")"
rep=${1:-3}
printf '| support / dx | neighbours per particle (full list) | sph/porous us/particle-step | sph/rhosum+taitwater us/particle-step | ratio |\n|---|---|---|---|---|\n'
for ratio in 2.6 4.0; do
  best_p=1e9; best_l=1e9; nb=0
  for r in $(seq "$rep"); do
    for st in porous lammps; do
      out=$(lmp -in in.sph_cost.lmp -var style $st -var n 20 -var ratio $ratio -var nsteps 100 -log none)
      t=$(echo "$out" | awk '/^Loop time/ {print $4}')
      nb=$(echo "$out" | awk '/^Total # of neighbors/ {print $6/8000}')
      if [ "$st" = porous ]; then best_p=$(python3 -c "print(min($best_p,$t))"); else best_l=$(python3 -c "print(min($best_l,$t))"); fi
    done
  done
  python3 -c "p=$best_p/8e5*1e6; l=$best_l/8e5*1e6; print(f'| $ratio | $nb | {p:.2f} | {l:.2f} | {p/l:.2f} |')"
done
