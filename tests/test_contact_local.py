"""compute contact/local/clump: one row per touching sphere-sphere sub-contact of pair
granular/clump (doc/compute_contact_local_clump.rst).

References: two clumps with a known overlap delta give fn = kn delta (khalili2024 grain:
kn = 5e6 N/m, no dashpot) on the line of the sphere centres, the contact point in the middle
of the overlap, the branch vector between the clump centres; a prescribed sliding motion
gives |ft| = mu fn with the slip flag; the rows' forces are the pair's per-atom forces
(Newton's third law); in a dense packing the number of rows equals the pair's own count of
sub-contacts (compute pair granular/clump, c_p[1]) and a brute-force count of overlapping
sphere pairs, on 1 and 2 ranks, newton on and off; dump local writes the rows.
"""
import numpy as np
import pytest

from conftest import new_lammps, run_lmp

D = 4.5e-3
R = D / 2
OV = 0.8
A = 0.5 * (1 - OV) * D
KN = 5e6
MU = 0.5

TWO = """
units si
atom_style sphere
atom_modify map array
comm_modify vel yes
boundary f f f
fix cl all property/atom d2_clump 4 ghost yes
region box block -0.02 0.02 -0.02 0.02 -0.02 0.02
create_box 1 box
create_atoms 1 single 0 0 0
create_atoms 1 single {x2} {y2} 0
set_clump all diameter {D} overlap {OV} axis 1 0 0 material khalili2024.demsph grain
pair_style granular/clump
pair_coeff * * file khalili2024.demsph grain
compute cc all contact/local/clump
compute p all pair granular/clump
thermo_style custom step c_p[1] c_p[2]
timestep 1e-6
"""


def rows(L):
    from lammps import LMP_STYLE_LOCAL, LMP_TYPE_ARRAY
    a = L.numpy.extract_compute("cc", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY)
    if a is None:
        return np.zeros((0, 17))
    return np.array(a, dtype=float).reshape(-1, 17).copy()


def forces(L):
    tag = L.numpy.extract_atom("id")
    f = np.array(L.numpy.extract_atom("f"))
    return {int(t): f[k].copy() for k, t in enumerate(tag)}


def oriented(r):
    """Row as seen from body 1 = atom 1: flip normal, branch and force if id1 == 2."""
    s = 1.0 if r[0] == 1 else -1.0
    return s * r[5:8], s * r[8:11], r[11], s * r[12:15]


def test_end_to_end_contact_fn_is_kn_overlap():
    """Clumps on one axis: the + sphere of 1 touches the - sphere of 2 with overlap delta."""
    delta = 2.0e-5
    x2 = 2 * A + 2 * R - delta
    L = new_lammps()
    try:
        L.commands_string(TWO.format(x2=x2, y2=0, D=D, OV=OV))
        L.command("run 0")
        r = rows(L)
        assert r.shape == (1, 17)
        n, b, fn, ft = oriented(r[0])
        assert sorted(r[0, :2]) == [1, 2]
        assert fn == pytest.approx(KN * delta, rel=1e-9)
        assert r[0, 16] == pytest.approx(delta, rel=1e-9)
        np.testing.assert_allclose(n, [1, 0, 0], atol=1e-12)
        np.testing.assert_allclose(b, [x2, 0, 0], rtol=1e-12)
        np.testing.assert_allclose(r[0, 2:5], [A + R - delta / 2, 0, 0], rtol=1e-9, atol=1e-15)
        np.testing.assert_allclose(ft, 0, atol=1e-12)
        assert r[0, 15] == 0
        f = forces(L)
        np.testing.assert_allclose(f[2], fn * n + ft, rtol=1e-12)
        np.testing.assert_allclose(f[1], -f[2], rtol=1e-12)
        assert L.get_thermo("step") == 0
        assert L.last_thermo()["c_p[1]"] == 1
    finally:
        L.close()


def test_side_by_side_two_subcontacts_sliding_and_newton_third_law():
    """Parallel clumps side by side touch with both sphere pairs; body 2 driven along the
    axis slides: each sub-contact has |ft| = mu fn, slip flag 1, ft opposing the motion,
    and the rows' forces sum to the pair's force on each body."""
    delta = 1.0e-5
    y2 = 2 * R - delta
    L = new_lammps()
    try:
        L.commands_string(TWO.format(x2=0, y2=y2, D=D, OV=OV))
        L.commands_string("group mover id 2\nfix mv mover move linear 0.05 0 0\nrun 0\n")
        r = rows(L)
        assert r.shape == (2, 17)
        for row in r:
            n, b, fn, ft = oriented(row)
            assert fn == pytest.approx(KN * delta, rel=1e-9)
            np.testing.assert_allclose(n, [0, 1, 0], atol=1e-12)
            np.testing.assert_allclose(b, [0, y2, 0], rtol=1e-12, atol=1e-15)
            assert row[15] == 0
        L.command("run 200")
        r = rows(L)
        assert r.shape == (2, 17)
        total = np.zeros(3)
        for row in r:
            n, b, fn, ft = oriented(row)
            assert row[15] == 1                                   # sliding
            assert np.linalg.norm(ft) == pytest.approx(MU * fn, rel=1e-9)
            assert ft[0] < 0 and abs(ft[1]) < 0.01 * abs(ft[0])      # opposes 2's motion (+x)
            assert abs(np.dot(ft, n)) < 1e-12 * fn
            total += fn * n + ft
        f = forces(L)
        np.testing.assert_allclose(f[2], total, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(f[1], -total, rtol=1e-9, atol=1e-12)
        assert L.last_thermo()["c_p[1]"] == 2 and L.last_thermo()["c_p[2]"] == 1
    finally:
        L.close()


def test_group_selects_contacts_with_both_bodies_in_it():
    L = new_lammps()
    try:
        L.commands_string(TWO.format(x2=0, y2=2 * R - 1e-5, D=D, OV=OV))
        L.commands_string("group one id 1\ncompute c1 one contact/local/clump\nrun 0\n")
        from lammps import LMP_STYLE_LOCAL, LMP_SIZE_ROWS
        assert L.extract_compute("c1", LMP_STYLE_LOCAL, LMP_SIZE_ROWS) == 0
        assert rows(L).shape[0] == 2
    finally:
        L.close()


PACK = """
units si
atom_style sphere
atom_modify map array
boundary p p p
newton {newton}
comm_modify vel yes
fix cl all property/atom d2_clump 4 ghost yes
lattice sc 0.005
region box block 0 6 0 6 0 6
create_box 1 box
create_atoms 1 box
set_clump all diameter 4.5e-3 overlap 0.8 axis random 77 material khalili2024.demsph grain
pair_style granular/clump
pair_coeff * * file khalili2024.demsph grain
velocity all create 1.0 4928 dist gaussian
fix integrate all nve/clump damp 0.2
compute cc all contact/local/clump
compute p all pair granular/clump
thermo_style custom step c_p[1] c_p[2]
thermo 25
timestep 1.5e-6
dump d all local 25 contacts.dump c_cc[*]
dump_modify d format float %.17g
dump a all custom 25 atoms.dump id x y z radius d_clump[1] d_clump[2] d_clump[3] d_clump[4]
dump_modify a sort id format float %.17g
run 100
"""


def brute_force_count(atoms, box):
    """Overlapping sphere pairs of distinct clumps (minimum image, periodic cube)."""
    x = np.column_stack([atoms["x"], atoms["y"], atoms["z"]])
    e = np.column_stack([atoms["d_clump[1]"], atoms["d_clump[2]"], atoms["d_clump[3]"]])
    a = atoms["d_clump[4]"][:, None]
    r = atoms["radius"] - atoms["d_clump[4]"]
    cen = np.concatenate([x + a * e, x - a * e])
    body = np.concatenate([np.arange(len(x))] * 2)
    rad = np.concatenate([r, r])
    d = cen[:, None, :] - cen[None, :, :]
    d -= box * np.round(d / box)
    dist = np.linalg.norm(d, axis=2)
    touch = (dist < rad[:, None] + rad[None, :]) & (body[:, None] < body[None, :])
    return int(touch.sum())


def read_local(path):
    """{step: rows} of a dump local file."""
    lines = open(path).read().splitlines()
    out, i = {}, 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            step, n = int(lines[i + 1]), int(lines[i + 3])
            out[step] = np.array([[float(v) for v in l.split()] for l in lines[i + 9:i + 9 + n]]
                                 ).reshape(n, -1)
            i += 9 + n
        else:
            i += 1
    return out


def read_atoms(path):
    lines = open(path).read().splitlines()
    out, i = {}, 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            step, n = int(lines[i + 1]), int(lines[i + 3])
            cols = lines[i + 8].split()[2:]
            data = np.array([[float(v) for v in l.split()] for l in lines[i + 9:i + 9 + n]])
            out[step] = {c: data[:, k] for k, c in enumerate(cols)}
            i += 9 + n
        else:
            i += 1
    return out


@pytest.mark.parametrize("nprocs,newton", [(1, "on"), (2, "on"), (2, "off")])
def test_packing_count_equals_pair_and_brute_force(tmp_path, nprocs, newton):
    from conftest import parse_thermo
    log = run_lmp(PACK.format(newton=newton), tmp_path, nprocs=nprocs)
    thermo = {int(r["Step"]): r for r in parse_thermo(log)}
    local = read_local(tmp_path / "contacts.dump")
    atoms = read_atoms(tmp_path / "atoms.dump")
    assert sorted(local) == [0, 25, 50, 75, 100]
    for step, r in local.items():
        assert r.shape[0] == thermo[step]["c_p[1]"], step
        assert r.shape[0] == brute_force_count(atoms[step], 0.03), step
        # each body pair once; unit normals; fn = kn delta (no dashpot)
        pairs = {tuple(sorted(p)) for p in r[:, :2].astype(int)}
        assert len(pairs) == thermo[step]["c_p[2]"]
        np.testing.assert_allclose(np.linalg.norm(r[:, 5:8], axis=1), 1, rtol=1e-12)
        np.testing.assert_allclose(r[:, 11], KN * r[:, 16], rtol=1e-9)
        assert np.all(np.abs(np.linalg.norm(r[:, 12:15], axis=1)) <= MU * r[:, 11] * (1 + 1e-9))
    assert local[0].shape[0] > 100


def test_requires_pair_granular_clump():
    L = new_lammps()
    try:
        L.commands_string("""
units si
atom_style sphere
region box block 0 1 0 1 0 1
create_box 1 box
create_atoms 1 single 0.5 0.5 0.5
pair_style zero 0.1
pair_coeff * *
compute cc all contact/local/clump
""")
        with pytest.raises(Exception, match="requires pair_style granular/clump"):
            L.command("run 0")
        with pytest.raises(Exception, match="takes no arguments"):
            L.command("compute c2 all contact/local/clump extra")
    finally:
        L.close()


def test_compute_does_not_change_the_run(tmp_path):
    """Invoking the compute every step (dump local) leaves the trajectory bitwise equal."""
    base = PACK.format(newton="on").replace("pair_coeff * * file khalili2024.demsph grain",
                                            "pair_coeff 1 1 kn 5e6 kt 5e6 mu 0.5 dampn 0.1 dampt 0.1")
    with_c = base.replace("dump d all local 25", "dump d all local 1")
    without = "\n".join(l for l in base.splitlines()
                        if not l.startswith(("dump d ", "dump_modify d ")))
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    run_lmp(with_c, tmp_path / "a", nprocs=2)
    run_lmp(without, tmp_path / "b", nprocs=2)
    assert (tmp_path / "a" / "atoms.dump").read_text() == (tmp_path / "b" / "atoms.dump").read_text()
    assert len(read_local(tmp_path / "a" / "contacts.dump")) == 101
