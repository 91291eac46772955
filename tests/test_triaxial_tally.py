"""compute triaxial's radial stress is tallied by pair granular/clump while it computes the
contacts (src/DEMSPH/demsph_tally.h): the full contact force on each node, tangential part
included, so a rough (frictional) membrane is measured exactly.

Scene: the membrane grid of tests/test_membrane.py (28 x 45 nodes, centre radius RC,
undeformed and not integrated, so its geometry stays that of the regular prism) and one
sphere (D 3 mm) touching one interior node with a contact normal tilted 15 degrees from
the radius, held at constant velocity (fix setforce) sliding along z, grain-membrane
friction mu 0.3.  Formula checked (doc/compute_triaxial.rst):

    sigma_r = sum_{rows 1..NROW-2} F_i . e_r,i / sum_{rows 1..NROW-2} A_in,i n_i . e_r,i

with F_i the pair's force on node i (fix store/force before fix membrane: the pair force
alone) and, for the prism, n_i . e_r,i = 1, A_in,i = RC sin(2 pi / NCOL) dz (RC - r_m)/RC."""
import numpy as np
import pytest

from conftest import parse_thermo, read_dump, run_lmp

R_IN, DM, H, NCOL, NROW = 12.5e-3, 0.87e-3, 48e-3, 45, 28
RC = R_IN + 0.5 * DM
DZ = H / (NROW - 1)
RG = 1.5e-3                      # sphere radius
GAP = RG + 0.5 * DM - 0.05e-3    # centre distance: overlap 0.05 mm
TILT = 0.5e-3                    # z offset of the sphere from node (row 10, col 0)


def write_scene(path):
    from demsph.specimen import membrane_grid
    nodes = membrane_grid(R_IN, DM, H, NCOL, NROW)
    d0 = np.sqrt(GAP ** 2 - TILT ** 2)
    g = (RC - d0, 0.0, 10 * DZ + TILT)
    with open(path, "w") as fp:
        fp.write(f"tally scene\n\n{len(nodes) + 1} atoms\n2 atom types\n\n")
        fp.write("-0.03 0.03 xlo xhi\n-0.03 0.03 ylo yhi\n-0.01 0.06 zlo zhi\n\nAtoms # sphere\n\n")
        for k, x in enumerate(nodes):
            fp.write(f"{k + 1} 2 {DM} 1100 {x[0]:.17g} {x[1]:.17g} {x[2]:.17g}\n")
        fp.write(f"{len(nodes) + 1} 1 {2 * RG} 2650 {g[0]:.17g} {g[1]:.17g} {g[2]:.17g}\n")
        fp.write("\nClumps\n\n")
        for k in range(len(nodes) + 1):
            fp.write(f"{k + 1} 0 0 1 0\n")


SCENE = r"""
units si
atom_style sphere
atom_modify map array
boundary f f f
comm_modify vel yes cutoff 6e-3
fix cl all property/atom d2_clump 4 ghost yes
read_data scene.data fix cl NULL Clumps
group memb type 2
group grains type 1
set type 2 density 5e5
pair_style granular/clump
pair_coeff * * file khalili2024.demsph grain membrane
pair_coeff 1 2 kn 5e6 kt 5e6 mu {mu}
neigh_modify exclude type 2 2
fix bot grains wall/clump file khalili2024.demsph grain zplane 0 NULL friction no
fix top grains wall/clump file khalili2024.demsph grain zplane NULL 0.048 friction no
fix st memb store/force
fix mb memb membrane grid 28 45 1 axis 0 0 pressure 0 kspring 3000 walls bot top
compute tx grains triaxial membrane mb walls bot top
fix ig grains nve/clump
fix hold grains setforce 0 0 0
velocity grains set 0 0 1.0
timestep 1e-7
thermo_style custom step c_tx[6] c_tx[12]
thermo_modify format float %.17g
thermo 50
run 200
write_dump all custom f.dump id type x y z f_st[1] f_st[2] f_st[3] modify sort id format float %.17g
"""


@pytest.mark.parametrize("mu", [0.0, 0.3])
def test_radial_stress_is_the_pair_force_over_the_projected_area(tmp_path, mu):
    write_scene(tmp_path / "scene.data")
    log = run_lmp(SCENE.format(mu=mu), tmp_path)
    last = parse_thermo(log)[-1]
    d = read_dump(tmp_path / "f.dump")
    m = d["type"] == 2
    x, y, z = d["x"][m], d["y"][m], d["z"][m]
    fx, fy, fz = d["f_st[1]"][m], d["f_st[2]"][m], d["f_st[3]"][m]
    row = (d["id"][m] - 1) // NCOL
    r = np.hypot(x, y)
    fr = (fx * x + fy * y) / r
    inner = (row > 0) & (row < NROW - 1)
    a_in = RC * np.sin(2 * np.pi / NCOL) * DZ * (RC - 0.5 * DM) / RC
    area = inner.sum() * a_in
    want = fr[inner].sum() / area
    assert np.count_nonzero(fr) == 1 and fr[inner].sum() > 0    # one node, pushed outwards
    assert last["c_tx[6]"] == pytest.approx(want, rel=1e-9)
    # the part of the radial force that is not along the contact normal: zero without
    # friction, 1 % of it with mu 0.3 (the sphere slides along z; measured 0.0102), 1e7 times
    # the tolerance of the equality above
    g = d["type"] == 1
    k = np.flatnonzero(fr)[0]
    n = np.array([d["x"][g][0] - x[k], d["y"][g][0] - y[k], d["z"][g][0] - z[k]])
    n /= np.linalg.norm(n)
    f = np.array([fx[k], fy[k], fz[k]])
    ft = f - (f @ n) * n
    er = np.array([x[k], y[k], 0.0]) / r[k]
    share = abs(ft @ er) / abs(f @ er)
    print(f"mu {mu}: sigma_r {last['c_tx[6]']:.6g} Pa, tangential share of the radial force {share:.3g}")
    if mu == 0.0:
        assert share < 1e-12
    else:
        assert share > 0.005
