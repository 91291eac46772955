# Shared by bench/table3_cost.sh and bench/table3_floor.sh (sourced, with HERE and W set):
# the work directory W with the inputs, the Table-3 variables T3, run (2 ranks), the
# consolidated restart of the Table-3 specimen (prepared once: stages 1-2 of
# in.triaxial_undrained_saturated), and the Loop time / breakdown readers of a log.
EX=$HERE/examples/triaxial_undrained
mkdir -p "$W" && cd "$W"
cp "$EX"/in.triaxial_undrained_saturated "$EX"/sph_fill.py "$HERE"/bench/in.dry_undrained_restart .
T3="-var nrow 72 -var ncol 89 -var first 2107 -var H0 0.12754584 -var restart table3_cons.restart"
run() { mpirun -np 2 -x LAMMPS_PLUGIN_PATH -x LAMMPS_POTENTIALS -x PYTHONPATH lmp "$@" > /dev/null; }
[ -f data.table3 ] || python -m demsph.specimen --n 2106 --radius 25e-3 --out data.table3 > /dev/null
# shellcheck disable=SC2086
[ -f table3_cons.restart ] || run -in in.triaxial_undrained_saturated -var data data.table3 $T3 -var stop12 yes -log log.prep
loop() { awk '/^Loop time/ {t=$4} END {printf "%.2f", t}' "$1"; }
parts() { awk '/^Loop time/ {n++} n && /^(Pair|Neigh|Comm|Modify|Other) +\|/ {p[$1]=($1=="Other") ? $4 : $5} END {printf "Pair %.2f Neigh %.2f Comm %.2f Modify %.2f Other %.2f", p["Pair"], p["Neigh"], p["Comm"], p["Modify"], p["Other"]}' "$1"; }
