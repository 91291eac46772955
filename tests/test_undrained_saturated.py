"""The saturated undrained triaxial test of the quick specimen
(examples/triaxial_undrained/in.triaxial_undrained_saturated): the SPH pore fluid (pair
sph/porous in hybrid/overlay with granular/clump, fix membrane/boundary, set_sph saturate,
fix sph/drag) in the 200-clump specimen, sheared undrained by fix servo/undrained *field yes*.

One module-scoped fixture runs stages 1-2 of the example (radius expansion, consolidation at
50 kPa; 2 ranks, about 40 s) and keeps its consolidated restart; each test starts stage 3
(the fluid) from it at the coarse SPH resolution of the example's quick settings (h = 6.97 mm,
dx = 5.36 mm, 117 fluid and 1098 boundary particles, c0 = 10 m/s, alpha 1.0).  The
pair-hybrid regression test needs no fixture."""
import pathlib
import shutil
import subprocess

import numpy as np
import pytest

from conftest import parse_thermo, run_lmp

EXAMPLE = pathlib.Path(__file__).resolve().parent.parent / "examples" / "triaxial_undrained"
INPUT = EXAMPLE / "in.triaxial_undrained_saturated"
# pback 1000 Pa (rho0 c0^2/100, the pair's former default) is the set-up these tests were
# measured with; with the present default (B = 14.3 kPa) the front test below sees its peak
# (849 Pa at step 2360) without the decay within 1000 steps: not yet re-measured.  The
# coupling interval is the example's default (every auto = 58 steps since 22 Dec 2026, every
# 20 before) unless a test sets it; the figures in the docstrings were measured with every 1
# unless they say otherwise
QUICK = {"dx": 5.36e-3, "layers": 3, "aart": 1.0, "pback": 1000}
# the example's time step (1.5e-6 s since the damped time-step guard; the figures below
# marked "at 2e-6 s" were measured before): windows are set in time, not in steps
DT = 1.5e-6


@pytest.fixture(scope="module")
def cons(tmp_path_factory):
    from demsph.specimen import make_specimen, write_specimen
    wd = tmp_path_factory.mktemp("saturated")
    clumps, nodes, info = make_specimen(200, 12.5e-3)
    write_specimen(wd / "data.specimen", clumps, nodes, info)
    args = {"data": "data.specimen", "nrow": info["nrow"], "ncol": info["ncol"],
            "first": info["first"], "H0": f"{info['H0']:.12g}", "stop12": "yes",
            "restart": "cons.restart"}
    log = run_lmp(INPUT.read_text(), wd, 2, variables=args, timeout=900)
    assert (wd / "cons.restart").exists()
    return dict(dir=wd, info=info, args=args, log=log)


def stage3(cons, wd, **var):
    """Stage 3 (+ 4) of the example from the fixture's consolidated restart."""
    wd.mkdir(parents=True, exist_ok=True)
    shutil.copy(cons["dir"] / "cons.restart", wd / "cons.restart")
    args = dict(cons["args"], stop12="no", skip12="yes", fill=str(EXAMPLE / "sph_fill.py"),
                python=shutil.which("python") or "python", **QUICK)
    args.update(var)
    log = run_lmp(INPUT.read_text(), wd, 2, variables=args, timeout=900)
    return log, np.loadtxt(wd / args.get("out", "saturated.txt"))


def test_granular_clump_in_hybrid_overlay_keeps_the_mixed_pairs(tmp_path):
    """pair_coeff granular/clump file ... mat_1 mat_2 sets the mixed pair 1-2 itself: in
    pair_style hybrid/overlay with a second sub-style that covers every type pair (here
    *zero*, as sph/porous does), pair hybrid maps a pair to a sub-style only where its setflag
    is set, and before the fix the grain-membrane pairs went to the other style alone: no
    contact (measured on the consolidated specimen: 354 instead of 433 contact pairs, the
    grains went through the membrane, "Lost atoms").  A grain (type 1, material grain)
    pressed on a membrane particle (type 2, material membrane): the same contact force with
    granular/clump alone and inside hybrid/overlay with zero.  Fails without the fix (force 0
    in the hybrid run: checked once by reverting the mixed-pair loop of
    PairGranularClump::coeff)."""
    scene = """
units si
atom_style sphere
atom_modify map array
boundary f f f
comm_modify vel yes
fix cl all property/atom d2_clump 4 ghost yes
region box block -0.01 0.01 -0.01 0.01 -0.01 0.01
create_box 2 box
create_atoms 1 single 0 0 0
create_atoms 2 single 0.0026 0 0
set atom 1 diameter 4.5e-3 density 2650
set atom 2 diameter 0.87e-3 density 5e5
{pair}
neighbor 0.5e-3 bin
compute pg all pair granular/clump
thermo_style custom step c_pg[2]
run 0
variable fx equal fx[1]
print "FX ${{fx}} NPAIR $(c_pg[2])"
"""
    out = {}
    for k, pair in {
        "alone": "pair_style granular/clump\npair_coeff * * file khalili2024.demsph grain membrane",
        "hybrid": "pair_style hybrid/overlay granular/clump zero 0.015\n"
                  "pair_coeff * * granular/clump file khalili2024.demsph grain membrane\n"
                  "pair_coeff * * zero"}.items():
        wd = tmp_path / k
        wd.mkdir()
        log = run_lmp(scene.format(pair=pair), wd, 1)
        line = next(l for l in log.splitlines() if l.startswith("FX "))
        out[k] = (float(line.split()[1]), float(line.split()[3]))
    assert out["alone"][1] == 1 and out["alone"][0] < -1.0    # overlap 0.07 mm: a real contact
    assert out["hybrid"][1] == 1
    assert out["hybrid"][0] == pytest.approx(out["alone"][0], rel=1e-12)


# columns of the example's output file (saturated.txt)
EA, EV, Q, PP, U, DPTB, KEF, PMEAN = 1, 2, 3, 4, 5, 14, 12, 13


def test_pore_pressure_front_after_the_start_of_loading(cons, tmp_path):
    """The paper's transient phase: right after the top platen starts to move (0.05 m/s), a
    pressure disturbance forms at the top and crosses the specimen (c0 = 10 m/s: one crossing
    H/c0 = 4.7 ms = 3160 steps of 1.5e-6 s; its scale rho0 c0 v = 500 Pa).  Two runs from
    the same saturated state (1 ms of settling): loaded, and with the platen held (vshear 0), so
    that the drift of the fluid (doc/pair_sph_porous.rst, known limitation) cancels; the
    signal is the difference (loaded - held) of the top-minus-bottom EOS pressure on the axis
    (fluid within dx of the axis, top and bottom quarters of the height), every 20 steps.
    Measured: it grows from 0 to -268 Pa at 1560 steps (0.66 H/c0; the top goes below the
    bottom: the dense skeleton dilates at the moving platen first), decays to -218 Pa at
    2200-2300 steps (19 % below the peak), then grows again with the continued loading
    (-293 Pa at 3000 steps); with every 20 (the example's default then): peak 276 Pa at 1560
    steps, then down to 228 Pa (17 %).  (These figures at 2e-6 s, 500 settling steps; at the
    example's 1.5e-6 s since the damped time-step guard, 22 Dec 2026, with the same times:
    peak 662 Pa at 4.56 ms (3040 steps, 0.96 H/c0), then down to 545 Pa, 18 % below, within
    2 ms.)  Asserted: a peak of at least 150 Pa within the first crossing (4.74 ms), not at
    its start (0.4 ms), and a decay of at least 10 % within 2 ms after it.  Run with every 20,
    not the example's every auto (58 steps, a hold of half the acoustic limit, chosen for q and
    u, bench/RESULTS_saturated_sweep.md): with it the peak is 644 Pa at 4.71 ms and the decay
    within 2 ms only 6 %: the transient field wants the finer coupling (README.md).  Fails when
    the loaded run does not load (vshear 0 in both: the difference is 0; checked once)."""
    runs = {}
    for k, v in (("load", 0.05), ("hold", 0.0)):
        log, out = stage3(cons, tmp_path / k, nsat=round(1e-3 / DT), nload=round(6e-3 / DT),
                          vshear=v, nprint=20, nthermo=500, out="front.txt", every=20)
        runs[k] = out
    a, b = runs["load"], runs["hold"]
    n = min(len(a), len(b))
    s = np.abs(a[:n, DPTB] - b[:n, DPTB])
    t = (a[:n, 0] - a[0, 0]) * DT
    np.savetxt(tmp_path / "front_signal.txt", np.column_stack([t, s]))
    first = t <= 4.74e-3                 # one crossing H/c0
    k = int(np.argmax(np.where(first, s, -1.0)))
    after = (t > t[k]) & (t <= t[k] + 2e-3)
    print("front peak", s[k], "Pa at", t[k], "s; min after", s[after].min())
    assert s[k] > 150.0, f"no pressure front: largest |dp| {s[k]:.1f} Pa in the first crossing"
    assert 4e-4 <= t[k], f"peak at the start ({t[k]} s): not a front"
    assert s[after].min() < 0.9 * s[k], \
        f"no decay after the peak {s[k]:.1f} Pa at {t[k]} s: min {s[after].min():.1f} Pa"


DRY = r"""
units           si
atom_style      sphere
atom_modify     map array
boundary        f f f
newton          on
processors      1 1 *
read_restart    cons.restart
comm_modify     vel yes cutoff 8e-3
fix             cl all property/atom d2_clump 4 ghost yes
neighbor        0.5e-3 bin
neigh_modify    exclude type 2 2
pair_style      granular/clump dtsafety 0.8
pair_coeff      * * file khalili2024.demsph grain membrane grain grain
fix             bot grains wall/clump file khalili2024.demsph grain zplane 0 NULL friction no dtsafety 0.8
fix             top grains wall/clump file khalili2024.demsph grain zplane NULL {H0} friction no &
                motion velocity -{v} area v_A dtsafety 0.8
compute         tx grains triaxial membrane mb walls bot top
variable        A equal c_tx
{servo}
fix             mb memb membrane grid {nrow} {ncol} {first} axis 0 0 pressure {pressure} &
                kspring 3000 tension 0.1 damping 10 walls bot top
fix             ig grains nve/clump damp 0.7
fix             im memb nve/clump damp 0.1
timestep        1.5e-6
variable        ea equal c_tx[3]
variable        q  equal {q}
variable        pp equal {pp}
fix             pr all print 200 "$(v_ea:%.6g) $(v_q:%.6g) $(v_pp:%.6g)" file path.txt screen no
thermo          5000
run             {n}
"""


EAMAX_RATIO, LATE_RATIO = 0.15, 0.12    # sheared to 15 %, ratios over 12-15 %


def test_drained_and_undrained_reach_the_same_stress_ratio(cons, tmp_path):
    """Drained vs undrained consistency: from the one consolidated restart of the fixture
    (dense, porosity 0.304, consolidated at 50 kPa), an undrained test (fix servo/undrained,
    membrane at 50 kPa - u) and two drained ones (membrane at 50 kPa, and at 250 kPa) sheared
    to 15 % axial strain at 0.1 m/s (twice the example's speed, to keep the test cheap: 35 600
    steps each, dry: the fluid's EOS field changes the undrained q, u, p' by 1-4 % in 1 % bins
    to 5 %, examples/triaxial_undrained/README.md); q/p' and p' are the means over the outputs
    at 12-15 %.  At large strain both kinds of path approach the critical state, where q/p'
    is the critical-state ratio *at the path's mean effective stress*: in this model it falls
    with the stress level (the dense specimen dilates less under a higher cell pressure, and
    the membrane drapes deeper over the grains), and the undrained path ends at a p' several
    times the drained 50 kPa test's.  So the drained test that is compared is the one at the
    undrained path's stress level (250 kPa: p' 393 kPa against the undrained path's 299 kPa).
    Measured (25 Dec 2026): q/p' undrained 1.088, drained at 250 kPa 1.090 (0.2 % apart),
    drained at 50 kPa 1.236 (p' 85 kPa); at 8-10 % (a one-off run) 1.169, 1.140 and 1.343.  Asserted: the
    undrained ratio within 5 % of the drained one at 250 kPa (25 times the measured
    difference, half the +-10 % scatter of single 2 % bins of this 200-clump specimen,
    examples/triaxial_drained/README.md), the two p' within a factor 2 of
    each other, and the drained ratio at 50 kPa above that at 250 kPa (13 % measured).
    Fails if the undrained path used the total mean stress p' + u instead of p' (checked
    once: ratio 2.417) or if the servo did not hold the volume (the path would be a drained
    one at 50 kPa).  (Until 25 Dec 2026 this test compared with the 50 kPa drained test only,
    at 8-10 % and within 15 %: 1.169 against 1.367, 14.5 % apart.)  About 40 s with the
    fixture."""
    info = cons["info"]
    common = dict(H0=f"{info['H0']:.12g}", nrow=info["nrow"], ncol=info["ncol"],
                  first=info["first"], v=0.1)
    n = int(np.ceil(EAMAX_RATIO * 0.04742 / (0.1 * DT)))
    scenes = {"undrained": DRY.format(
        servo="fix und all servo/undrained triaxial tx sigma3 50e3 kskel 1e7\n"
              "variable p3 equal 50e3-f_und", pressure="v_p3", q="f_und[6]",
        pp="f_und[7]", n=n, **common)}
    for s3 in ("50e3", "250e3"):
        scenes["drained " + s3] = DRY.format(servo="", pressure=s3, q=f"c_tx[5]-{s3}",
                                             pp=f"(c_tx[5]+2*{s3})/3", n=n, **common)
    ratio, pmean = {}, {}
    for k, text in scenes.items():
        wd = tmp_path / k.replace(" ", "_")
        wd.mkdir()
        shutil.copy(cons["dir"] / "cons.restart", wd / "cons.restart")
        run_lmp(text, wd, 2, timeout=900)
        a = np.loadtxt(wd / "path.txt")
        late = a[:, 0] >= LATE_RATIO
        ratio[k] = float(np.mean(a[late, 1] / a[late, 2]))
        pmean[k] = float(np.mean(a[late, 2]))
    print("RATIO", ratio, "P_EFF", pmean)
    assert ratio["undrained"] == pytest.approx(ratio["drained 250e3"], rel=0.05), ratio
    assert 0.5 < pmean["undrained"] / pmean["drained 250e3"] < 2.0, pmean
    assert ratio["drained 50e3"] > ratio["drained 250e3"], ratio


def test_drained_saturated_shear_follows_the_dry_shear(cons, tmp_path):
    """One specimen both ways (issue 14): the saturated specimen sheared **drained** through
    its base (``-var drain bottom``: fix sph/open below the bottom platen at the back
    pressure pb = rho0 c0^2/7, a porous stone under it, fix membrane/boundary ``open
    bottom``), against the dry drained test (the inline input DRY, no fluid) from the same
    consolidated restart, both to 5 % at the example's 0.05 m/s on 2 ranks.  The fluid adds
    only drag and the gradient of a small excess pore pressure, so the q - eps_a curves agree
    within the scatter of the dry model itself.  Measured (1 % bins of q from 0 to 5 %, dry
    1 rank / dry 2 ranks / saturated drained 1 rank, kPa): 163.4/162.5/170.1,
    156.9/152.8/149.8, 150.9/141.7/146.1, 127.9/131.8/123.3, 109.6/119.6/112.2: the dry test
    alone moves a bin by up to 9.1 % between 1 and 2 ranks (chaotic grain dynamics), the
    saturated one is within 4.5 % of the dry (mean over 1-5 %: -2.5 %).  Asserted: each 1 %
    bin from 1 to 5 % within 12 % and their mean within 6 % of the dry; the mean excess pore
    pressure |u| < 5 % of sigma3 (measured down to -2.5 kPa: the fluid lags the dilation);
    fluid mass inside + deleted - created = the initial to 1e-12 relative (printed with 15
    digits); the fluid drawn in through the base, -V_out, is the specimen's volume gain -dV
    within 15 % (the pore fluid is nearly incompressible: the EOS storage is a few per cent
    of it).  Measured with the example's default wallsolid auto (25 Dec 2026, this fixture,
    2 ranks, every auto): -V_out / -dV at 5 % 1.037 and 1.044 (two runs), the fluid's own
    volume change dV_f 1.07 of -dV, the storage -0.03 of it, the mean excess pore pressure
    -0.02 kPa at 4-5 %.  With wallsolid 0 (the former default) it was 1.47 (dV_f 2.38, the
    storage -0.92): the kernel's reach beyond the membrane counted as pore space drew fluid
    into the band next to it (examples/triaxial_undrained/README.md), and this assertion
    fails.  A sealed base (no inflow, V_out = 0) fails it too (by construction; not run).
    About 40 s with the fixture."""
    info = cons["info"]
    n = int(np.ceil(0.05 * 0.04696 / (0.05 * DT)))
    wd = tmp_path / "dry"
    wd.mkdir()
    shutil.copy(cons["dir"] / "cons.restart", wd / "cons.restart")
    run_lmp(DRY.format(servo="", pressure="50e3", q="c_tx[5]-50e3", pp="(c_tx[5]+2*50e3)/3", n=n,
                       H0=f"{info['H0']:.12g}", nrow=info["nrow"], ncol=info["ncol"],
                       first=info["first"], v=0.05), wd, 2, timeout=900)
    dry = np.loadtxt(wd / "path.txt")
    log, sat = stage3(cons, tmp_path / "sat", drain="bottom", pback="auto", nsat=3000,
                      eamax=0.05, out="drained.txt")
    assert "sheared drained to eps_a" in log
    bins = []
    for lo in (0.01, 0.02, 0.03, 0.04):
        qd = dry[(dry[:, 0] >= lo) & (dry[:, 0] < lo + 0.01), 1].mean()
        qs = sat[(sat[:, 1] >= lo) & (sat[:, 1] < lo + 0.01), 3].mean()
        bins.append((qd, qs))
    b = np.array(bins)
    print("q bins dry / saturated drained (kPa)", (b / 1e3).round(1).tolist())
    assert np.all(np.abs(b[:, 1] / b[:, 0] - 1) < 0.12), b
    assert abs(b[:, 1].sum() / b[:, 0].sum() - 1) < 0.06, b
    # columns of the drained output: ... u 5, V_out 8, dV 9, mass deleted 14, created 15, inside 16,
    # dV_f 18, stored 19, dV_sph 20
    assert np.abs(sat[:, 5]).max() < 0.05 * 50e3
    m = sat[:, 16] + sat[:, 14] - sat[:, 15]
    assert np.allclose(m, m[0], rtol=1e-12, atol=0)
    vout, dv = sat[-1, 8], sat[-1, 9]
    print("V_out", vout, "-dV", -dv, "dV_f", sat[-1, 18], "stored", sat[-1, 19], "dV_sph", sat[-1, 20])
    assert dv > 0 and -vout == pytest.approx(dv, rel=0.15), (vout, dv)


def test_drained_saturated_shear_with_wall_image(cons, tmp_path):
    """The drained shear of the test above with ``-var wall image`` (pair sph/porous wall
    image: the membrane's and the platens' boundary particles an image of the fluid's number
    density and porosity next to them, instead of wallsolid's fixed solid fraction): a random
    packing with a deforming membrane wall, 2 ranks.  Measured 25 Dec 2026 (this fixture, to
    5 %; in brackets wall extrapolate with wallsolid auto, the same day): fluid drawn in over
    the volume gain -V_out / -dV 1.031 (1.037), the fluid's own volume change dV_f / -dV
    1.034 (1.069), the EOS storage 0.004 (0.032) of -dV, the largest |u| 0.45 kPa (0.42).
    Asserted: mass inside + deleted - created = initial to 1e-12, -V_out and dV_f within 6 %
    of -dV, |u| < 5 % of sigma3."""
    log, sat = stage3(cons, tmp_path / "img", drain="bottom", pback="auto", nsat=3000,
                      eamax=0.05, out="drained.txt", wall="image")
    assert "wall image" in log and "sheared drained to eps_a" in log
    # the input gives the boundary particles their lattice volumes (cells differ from ring
    # to ring): no fallback error of pair sph/porous
    assert "no lattice volume" not in log
    m = sat[:, 16] + sat[:, 14] - sat[:, 15]
    assert np.allclose(m, m[0], rtol=1e-12, atol=0)
    vout, dv, dvf = sat[-1, 8], sat[-1, 9], sat[-1, 18]
    print("V_out", vout, "-dV", -dv, "dV_f", dvf, "stored", sat[-1, 19])
    assert dv > 0
    assert -vout == pytest.approx(dv, rel=0.06), (vout, dv)
    assert dvf == pytest.approx(dv, rel=0.06), (dvf, dv)
    assert np.abs(sat[:, 5]).max() < 0.05 * 50e3


def test_wall_bad_value_stops_before_anything_runs(tmp_path):
    """-var wall mirror: the input stops at its start with a message naming the value."""
    p = subprocess.run(["lmp", "-in", str(INPUT), "-var", "wall", "mirror", "-log", "none"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert p.returncode != 0
    assert "ERROR: -var wall mirror: must be extrapolate or image" in p.stdout


def test_drain_bad_value_stops_before_anything_runs(tmp_path):
    """-var drain sideways: the input stops at its start with a message naming the value
    (before stage 1, so no restart or data file of an earlier run is used)."""
    p = subprocess.run(["lmp", "-in", str(INPUT), "-var", "drain", "sideways", "-log", "none"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert p.returncode != 0
    assert "ERROR: -var drain sideways: must be none or bottom" in p.stdout
