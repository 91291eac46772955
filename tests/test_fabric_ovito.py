"""demsph.fabric (fabric tensor and anisotropy, analytic cases, dump local reader, series
against eps_a) and demsph.ovito (clumps as their two spheres, from text and h5 dumps)."""
import numpy as np
import pytest

from demsph import fabric, ovito
from conftest import run_lmp


def random_unit(n, seed=1):
    v = np.random.default_rng(seed).normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1)[:, None]


def test_isotropic_normals_give_identity_over_three():
    # the 3 axes and the 4 cube diagonals (both signs): exactly isotropic second moments
    axes = np.vstack([np.eye(3), -np.eye(3)])
    phi = fabric.fabric_tensor(axes)
    np.testing.assert_allclose(phi, np.eye(3) / 3, atol=1e-15)
    assert fabric.anisotropy(phi) == pytest.approx(0, abs=1e-15)
    diag = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)
    np.testing.assert_allclose(fabric.fabric_tensor(diag), np.eye(3) / 3, atol=1e-15)
    # random normals: I/3 to sampling error ~ 1/sqrt(N)
    phi = fabric.fabric_tensor(random_unit(200000))
    np.testing.assert_allclose(phi, np.eye(3) / 3, atol=5e-3)
    assert np.trace(phi) == pytest.approx(1.0, rel=1e-12)


def test_all_normals_along_z_and_axisymmetric_cases():
    n = np.tile([0.0, 0.0, 2.0], (10, 1))            # not normalised on purpose
    phi = fabric.fabric_tensor(n * np.array([1, 1, -1]) ** np.arange(10)[:, None])
    np.testing.assert_allclose(phi, np.diag([0, 0, 1]), atol=1e-15)
    assert fabric.anisotropy(phi) == pytest.approx(1.0, rel=1e-14)
    assert fabric.axial_anisotropy(phi) == pytest.approx(1.0, rel=1e-14)
    np.testing.assert_allclose(fabric.deviator(phi), np.diag([-1, -1, 2]) / 3, atol=1e-15)
    # normals in the xy plane, isotropic in it: phi = diag(1/2, 1/2, 0), a = 1/2, a_z = -1/2
    t = np.linspace(0, 2 * np.pi, 360, endpoint=False)
    phi = fabric.fabric_tensor(np.column_stack([np.cos(t), np.sin(t), 0 * t]))
    np.testing.assert_allclose(phi, np.diag([0.5, 0.5, 0]), atol=1e-14)
    assert fabric.anisotropy(phi) == pytest.approx(0.5, rel=1e-12)
    assert fabric.axial_anisotropy(phi) == pytest.approx(-0.5, rel=1e-12)
    # axially symmetric diag(p1, p3, p3): a = |p1 - p3| (any rotation of it)
    rng = np.random.default_rng(3)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    d = np.diag([0.5, 0.25, 0.25])
    assert fabric.anisotropy(q @ d @ q.T) == pytest.approx(0.25, rel=1e-12)


def test_weights():
    n = np.array([[1, 0, 0], [0, 0, 1]], float)
    phi = fabric.fabric_tensor(n, weights=[3, 1])
    np.testing.assert_allclose(phi, np.diag([0.75, 0, 0.25]), atol=1e-15)
    with pytest.raises(ValueError):
        fabric.fabric_tensor(n, weights=[1, 2, 3])
    assert np.isnan(fabric.fabric_tensor(np.zeros((0, 3)))).all()


SCENE = """
units si
atom_style sphere
atom_modify map array
boundary p p p
comm_modify vel yes
fix cl all property/atom d2_clump 4 ghost yes
lattice sc 0.005
region box block 0 6 0 6 0 6
create_box 1 box
create_atoms 1 box
set_clump all diameter 4.5e-3 overlap 0.8 axis random 77 material khalili2024.demsph grain
pair_style granular/clump
pair_coeff * * file khalili2024.demsph grain
fix integrate all nve/clump damp 0.2
compute cc all contact/local/clump
variable e equal step*1e-6
thermo_style custom step v_e
thermo 10
timestep 1.5e-6
dump d all local 10 contacts.dump c_cc[*]
dump_modify d format float %.17g
dump h all h5 10 atoms.h5 id type x y z radius d_clump[1] d_clump[2] d_clump[3] d_clump[4]
dump a all custom 10 atoms.txt id type x y z radius d_clump[1] d_clump[2] d_clump[3] d_clump[4]
dump_modify a sort id format float %.17g
run 30
"""


def test_reader_series_and_ovito_on_a_run(tmp_path):
    log = run_lmp(SCENE, tmp_path, nprocs=2)
    assert "ERROR" not in log
    c = fabric.read_contacts(tmp_path / "contacts.dump")
    assert sorted(c) == [0, 10, 20, 30]
    s0 = c[0]
    assert s0["normal"].shape == (len(s0["id1"]), 3) and s0["id1"].dtype == np.int64
    np.testing.assert_allclose(np.linalg.norm(s0["normal"], axis=1), 1, rtol=1e-12)
    np.testing.assert_allclose(s0["fn"], 5e6 * s0["overlap"], rtol=1e-9)
    fs = fabric.fabric_series(c)
    assert fs["phi"].shape == (4, 3, 3) and np.all(fs["ncontacts"] > 0)
    assert np.all((fs["a"] >= 0) & (fs["a"] <= 1))
    np.testing.assert_allclose(fs["phi"][0], fabric.fabric_tensor(s0["normal"]))
    r = fabric.anisotropy_vs_strain(tmp_path / "contacts.dump", tmp_path / "log.test", column="v_e")
    np.testing.assert_array_equal(r["step"], [0, 10, 20, 30])
    np.testing.assert_allclose(r["eps_a"], r["step"] * 1e-6)
    np.testing.assert_allclose(r["a"], fs["a"])
    r2 = fabric.anisotropy_vs_strain(c, {10: 0.1, 30: 0.3}, weight="fn")
    np.testing.assert_array_equal(r2["step"], [10, 30])
    # only the contacts among a subset of ids
    few = fabric.fabric_series(c, keep=range(1, 50))
    assert np.all(few["ncontacts"] < fs["ncontacts"])

    # OVITO converter: text and h5 inputs give the same spheres
    nt = ovito.convert(tmp_path / "atoms.txt", tmp_path / "spheres_txt.dump")
    nh = ovito.convert(tmp_path / "atoms.h5", tmp_path / "spheres_h5.dump")
    assert nt == nh == 4
    st = ovito.read_text_dump(tmp_path / "spheres_txt.dump")
    sh = ovito.read_text_dump(tmp_path / "spheres_h5.dump")
    atoms = ovito.read_text_dump(tmp_path / "atoms.txt")
    for (step, _, a), (_, _, b), (_, _, src) in zip(st, sh, atoms):
        for k in a:
            np.testing.assert_allclose(a[k], b[k], rtol=1e-9)
        assert len(a["id"]) == 2 * len(src["id"])
        # every sphere: radius R = radius - a, at distance a from its clump centre
        k = 5
        row = {c: src[c][k] for c in src}
        m = np.where(a["mol"] == row["id"])[0]
        assert sorted(a["id"][m]) == [2 * row["id"] - 1, 2 * row["id"]]
        R = row["radius"] - row["d_clump[4]"]
        np.testing.assert_allclose(a["radius"][m], R, rtol=1e-9)
        centre = np.array([row["x"], row["y"], row["z"]])
        e = np.array([row[f"d_clump[{i}]"] for i in (1, 2, 3)])
        xyz = np.column_stack([a["x"][m], a["y"][m], a["z"][m]])
        np.testing.assert_allclose(xyz[0], centre + row["d_clump[4]"] * e, rtol=1e-8)
        np.testing.assert_allclose(xyz[1], centre - row["d_clump[4]"] * e, rtol=1e-8)


def test_ovito_single_spheres_keep_one_sphere():
    s = ovito.clump_spheres([3, 4], [[0, 0, 0], [1, 0, 0]], [[1, 0, 0], [0, 0, 1]], [0.0, 0.1],
                            [0.5, 0.6], [1, 2])
    np.testing.assert_array_equal(s["id"], [5, 7, 8])
    np.testing.assert_array_equal(s["mol"], [3, 4, 4])
    np.testing.assert_allclose(s["radius"], [0.5, 0.5, 0.5])
    np.testing.assert_allclose(s["x"], [[0, 0, 0], [1, 0, 0.1], [1, 0, -0.1]])
