"""pair sph/porous every N (and fix sph/drag with it): the SPH and drag forces evaluated on
every N-th step (and at the set-up of each run) and held in between (doc/pair_sph_porous.rst,
"Coupling interval").  Scene: the periodic fluid + moving grains of test_sph_porous.py
(MOMENTUM: 1728 fluid particles, dx 1 mm, h 1.5 mm, c0 10 m/s, 64 grains of 1.5 mm, random
velocities up to 0.05 m/s, dt 1e-5 s; acoustic limit 0.25 h/c0 = 3.75e-5 s), with fix
sph/drag on the grains."""
import numpy as np
import pytest

from conftest import parse_thermo, read_dump, run_lmp
from test_sph_porous import MOMENTUM

DRAG = MOMENTUM.replace("fix nve all nve\n", "group grains type 2\nfix drag grains sph/drag mu 1e-3\nfix nve all nve\n")
assert "sph/drag" in DRAG


def _every(src, n):
    return src.replace("pback 1000 property none", f"pback 1000 property none every {n}")


def test_forces_are_held_between_full_evaluations(tmp_path):
    """every 3: the force on every atom (SPH + drag) at steps 1 and 2 equals that of step 0
    bit for bit, and step 3 is a new evaluation (the atoms moved: it differs); with every 1
    the forces of step 1 already differ from step 0."""
    src = _every(DRAG, 3).replace(
        "run 200\n", "dump f all custom 1 f.*.dump id fx fy fz\ndump_modify f sort id format float %.17g\nrun 3\n")
    run_lmp(src, tmp_path, 1)
    d = [read_dump(tmp_path / f"f.{k}.dump") for k in range(4)]
    for k in (1, 2):
        for c in ("fx", "fy", "fz"):
            assert np.array_equal(d[k][c], d[0][c]), (k, c)
    assert not np.array_equal(d[3]["fx"], d[0]["fx"])
    run_lmp(DRAG.replace("run 200\n", "dump f all custom 1 g.*.dump id fx fy fz\n"
                         "dump_modify f sort id format float %.17g\nrun 1\n"), tmp_path, 1)
    assert not np.array_equal(read_dump(tmp_path / "g.1.dump")["fx"], d[0]["fx"])


def test_held_forces_keep_momentum_and_follow_the_every_1_run(tmp_path):
    """Held forces are still exact action-reaction pairs: the total momentum of fluid and
    grains stays at its initial value to round-off with every 2 (SPH and drag held).  The
    trajectory follows every 1 to first order in the hold time N dt: after 200 steps the
    positions differ by less than 5 % of the largest displacement and the kinetic energy by
    less than 5 % (measured, every 2 = a hold of 0.53 of the acoustic limit: 1.4 % and 1.2 %;
    every 3 = 0.8 of it: 3.1 % and 3.6 %)."""
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    log1 = run_lmp(DRAG, tmp_path / "a", 1)
    log3 = run_lmp(_every(DRAG, 2), tmp_path / "b", 1)
    rows = parse_thermo(log3)
    P = np.array([[r["v_px"], r["v_py"], r["v_pz"]] for r in rows])
    ke = np.array([r["KinEng"] for r in rows])
    scale = np.sqrt(2 * ke[0] * 1e-6 * 1728)
    assert np.abs(P - P[0]).max() < 1e-12 * scale
    a = read_dump(tmp_path / "a" / "final.dump")
    b = read_dump(tmp_path / "b" / "final.dump")
    disp = 0.05 * 200 * 1e-5    # largest initial speed x time
    err = max(np.abs(a[k] - b[k]).max() for k in ("x", "y", "z"))
    ke1 = parse_thermo(log1)[-1]["KinEng"]
    print("position difference", err, "of", disp, "KE", ke[-1], ke1)
    assert err < 0.05 * disp
    assert ke[-1] == pytest.approx(ke1, rel=0.05)


def test_every_on_2_ranks_and_restart(tmp_path):
    """every 3 on 1 and 2 ranks: positions to 1e-15 m, forces to 1e-9 of the largest; a
    restart written at step 99 (a multiple of 3) continued for 99 steps equals the
    uninterrupted 198 steps (the set-up of the continued run is a full evaluation, as step 99
    is in the uninterrupted run)."""
    for d in ("np1", "np2", "cont"):
        (tmp_path / d).mkdir()
    src = _every(DRAG, 3)
    run_lmp(src, tmp_path / "np1", 1)
    run_lmp(src, tmp_path / "np2", 2)
    a = read_dump(tmp_path / "np1" / "final.dump")
    b = read_dump(tmp_path / "np2" / "final.dump")
    for k in ("x", "y", "z"):
        np.testing.assert_allclose(a[k], b[k], rtol=0, atol=1e-15)
    for k in ("fx", "fy", "fz"):
        np.testing.assert_allclose(a[k], b[k], rtol=0, atol=1e-9 * np.abs(a[k]).max())
    full = src.replace("run 200\n", "run 99\nwrite_restart mid.restart\nrun 99\n")
    run_lmp(full, tmp_path / "cont", 1)
    ref = read_dump(tmp_path / "cont" / "final.dump")
    cont = """
read_restart mid.restart
neighbor 0.3e-3 bin
group grains type 2
fix drag grains sph/drag mu 1e-3
fix nve all nve
timestep 1e-5
run 99
write_dump all custom cont.dump id x y z vx vy vz fx fy fz modify sort id format float %.17g
"""
    run_lmp(cont, tmp_path / "cont", 1)
    out = read_dump(tmp_path / "cont" / "cont.dump")
    for k in ("x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz"):
        np.testing.assert_allclose(out[k], ref[k], rtol=0, atol=1e-12 * max(np.abs(ref[k]).max(), 1e-30))


def test_every_beyond_the_acoustic_limit_is_an_error(tmp_path):
    """every 4 holds the forces for 4e-5 s > 0.25 h/c0 = 3.75e-5 s: the time-step guard stops
    the run and names the limit with the interval; every 0 is refused."""
    with pytest.raises(RuntimeError) as exc:
        run_lmp(_every(MOMENTUM, 4), tmp_path, 1)
    assert "ERROR" in str(exc.value) and "every 4" in str(exc.value), str(exc.value)[-2000:]
    with pytest.raises(RuntimeError) as exc:
        run_lmp(_every(MOMENTUM, 0), tmp_path, 1)
    assert "Illegal pair_style sph/porous every 0" in str(exc.value)
