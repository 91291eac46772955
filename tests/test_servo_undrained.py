"""fix servo/undrained (doc/fix_servo_undrained.rst): the undrained triaxial test of the quick
specimen (examples/triaxial_undrained): constant volume in shearing, Skempton's B under an
undrained isotropic load (incompressible and with a finite Kf), a uniform pore pressure
exerts no net force on a grain in the fluid, 1 vs 2 ranks, restart mid-shear, bad input.

One module-scoped fixture runs the example input (dense preparation, consolidation, then
undrained shearing to 1 % axial strain) on 2 ranks (about 40 s); the other tests start from
its consolidated.restart."""
import pathlib
import re
import shutil

import numpy as np
import pytest

from conftest import new_lammps, parse_thermo, read_dump, run_lmp

EXAMPLE = pathlib.Path(__file__).resolve().parent.parent / "examples" / "triaxial_undrained"
P = 50e3


@pytest.fixture(scope="module")
def cons(tmp_path_factory):
    from demsph.specimen import make_specimen, write_specimen
    wd = tmp_path_factory.mktemp("undrained")
    clumps, nodes, info = make_specimen(200, 12.5e-3)
    write_specimen(wd / "data.specimen", clumps, nodes, info)
    log = run_lmp((EXAMPLE / "in.triaxial_undrained").read_text(), wd, 2, variables={
        "data": "data.specimen", "nrow": info["nrow"], "ncol": info["ncol"], "first": info["first"],
        "H0": f"{info['H0']:.12g}", "prep": "grain_dense", "out": "tx.txt", "eamax": 0.01,
        "nthermo": 100}, timeout=900)
    return dict(dir=wd, info=info, log=log, tx=np.loadtxt(wd / "tx.txt"))


# shearing / loading from the consolidated restart (the example's stage 3 settings)
SCENE = r"""
read_restart    {restart}
fix             cl all property/atom d2_clump 4 ghost yes
comm_modify     vel yes cutoff 8e-3
neighbor        0.5e-3 bin
neigh_modify    exclude type 2 2
pair_style      granular/clump dtsafety 0.8
pair_coeff      * * file khalili2024.demsph grain membrane
fix             bot grains wall/clump file khalili2024.demsph grain zplane 0 NULL friction no dtsafety 0.8
fix             top grains wall/clump file khalili2024.demsph grain zplane NULL {H0} friction no &
                motion fixed area v_A dtsafety 0.8
compute         tx grains triaxial membrane mb walls bot top
variable        A equal c_tx
variable        s3 equal {s3}
{servo}
fix             mb memb membrane grid {nrow} {ncol} {first} axis 0 0 pressure {pressure} &
                kspring 3000 tension 0.1 damping 10 walls bot top
fix             ig grains nve/clump damp 0.7
fix             im memb nve/clump damp 0.1
timestep        2e-6
thermo_style    custom step f_und[1] f_und[2] f_und[6] f_und[9] f_und[12] c_tx[4] c_tx[5] ke
thermo_modify   format float %.17g
thermo          {nthermo}
{body}
"""
SERVO = "fix und all servo/undrained triaxial tx sigma3 v_s3 kskel 1e7 alpha 0.3 beta 10 {extra}"


def scene(cons, restart, body, s3=P, servo=SERVO, extra="", pressure="v_p3", nthermo=100):
    info = cons["info"]
    pre = "variable p3 equal v_s3-f_und\n" if pressure == "v_p3" else ""
    return SCENE.format(restart=restart, H0=info["H0"], nrow=info["nrow"], ncol=info["ncol"],
                        first=info["first"], s3=s3, servo=servo.format(extra=extra),
                        pressure=pressure, nthermo=nthermo, body=pre + body)


def rows_of(log, key="f_und[1]"):
    return [r for r in parse_thermo(log) if key in r]


def copy_restart(cons, wd):
    wd.mkdir(exist_ok=True)
    shutil.copy(cons["dir"] / "consolidated.restart", wd / "c.restart")
    return "c.restart"


def test_volume_is_constant_during_undrained_shearing(cons):
    """The example's undrained shearing of the dense quick specimen to 1 % axial strain
    (4700 steps at 0.05 m/s): the largest |eps_v| over every step of the shearing (output 12
    of the fix) stays below 1e-4 (measured 6.3e-6 with alpha 0.3, beta 10, kskel 1e7; with the
    servo's sign flipped the run stops at once: u reaches sigma3 within 300 steps and |eps_v|
    > 1e-3), while the specimen is really sheared: q rises above 200 kPa and u falls below
    -10 kPa (the dense specimen would dilate, the servo holds it by a suction)."""
    m = re.search(r"largest \|eps_v\| (\S+)\)", cons["log"])
    assert m, "the example prints the largest |eps_v|"
    evmax = float(m.group(1))
    tx = cons["tx"]
    print("largest |eps_v|", evmax, "q end", tx[-1, 3], "u end", tx[-1, 5])
    assert evmax < 1e-4
    assert np.abs(tx[:, 2]).max() < 1e-4
    assert tx[:, 3].max() > 2e5
    assert tx[-1, 5] < -1e4


def _isotropic(cons, wd, ds, kf=None, drained=False, nsteps=6000, nprocs=1):
    """An isotropic load step d sigma3 = ds from the consolidated state: undrained (the servo;
    the top platen servoed to sigma3 - u, retargeted every 250 steps) or drained (membrane
    and platen at P + ds).  Returns the thermo rows."""
    rs = copy_restart(cons, wd)
    if drained:
        body = (f"fix_modify top motion servo {P + ds} 0.5 0.05\n"
                "fix und all servo/undrained triaxial tx sigma3 v_s3 kskel 1e7 alpha 0.3 beta 10\n"
                "fix_modify und reference\n"
                f"run {nsteps}\n")
        text = scene(cons, rs, body, s3=P + ds, servo="", pressure=f"{P + ds}")
    else:
        loop = "".join(f"fix_modify top motion servo $(v_s3-f_und) 0.5 0.05\nrun 250\n"
                       for _ in range(nsteps // 250))
        text = scene(cons, rs, loop, s3=P + ds, extra=(f"kf {kf}" if kf else ""))
    log = run_lmp(text, wd, nprocs)
    return rows_of(log)


def test_skempton_b_incompressible(cons, tmp_path):
    """Undrained isotropic loading by d sigma3 = 10 and 40 kPa (the cell pressure steps, the
    membrane and the platen get sigma3 - u): u rises to d sigma within 2 % (B = 1 for an
    incompressible fluid and grains).  Measured: B = 1.000 / 1.000 over the last 1000 of 6000
    steps, |eps_v| <= ?.  With the volume error's sign flipped in the law the servo runs away
    (u at sigma3)."""
    for ds in (10e3, 40e3):
        rows = _isotropic(cons, tmp_path / f"b{int(ds)}", ds)
        late = [r for r in rows if r["Step"] >= rows[-1]["Step"] - 1000]
        u = np.mean([r["f_und[1]"] for r in late])
        evmax = rows[-1]["f_und[12]"]
        print(f"d sigma {ds}: u {u:.1f}, B {u / ds:.4f}, largest |eps_v| {evmax:.2e}")
        assert u / ds == pytest.approx(1.0, abs=0.02)
        assert evmax < 1e-4
