"""Drained triaxial tests of the quick specimen (examples/triaxial_drained): preparation by
radius expansion, isotropic consolidation, drained shearing of a dense and a loose specimen
(qualitative features of sand, not a curve fitted to itself), MPI and restart.

One module-scoped fixture runs the example input for both densities (about 1 minute on 2
ranks); the tests read its outputs.  The specimen boundary is fix membrane + two zplane
walls of fix wall/clump (bot, top) + compute triaxial (tx), which replaced fix membrane/wall
(the checks and tolerances are those of the tests of that fix)."""
import pathlib
import re
import shutil

import numpy as np
import pytest

from conftest import read_dump, run_lmp

EXAMPLE = pathlib.Path(__file__).resolve().parent.parent / "examples" / "triaxial_drained"
P = 50e3


# added to the example input after these lines (test outputs): after the radius expansion,
# the stresses; after consolidation (after consolidated.restart is written), every pair
# contact force (single(), through compute pair/local), the grain state and the platens over
# NAVG more steps at the servo, for an independent recomputation of the grains' stress tensor
# (the shearing then starts NAVG steps later than in the example); at the end, the positions
# (for the escape check against the local membrane)
NAVG = 72   # steps of the stress average after consolidation: 4 periods of the grains' ringing
EXTRA = {
    # the stresses after the radius expansion: time averages over the second half of each
    # relaxation (the fix is replaced at every growth step; printed after the last one): a
    # frictionless packing has rattlers that touch a platen or the membrane now and then
    "set_clump       grains diameter ${Dk} overlap 0.8 material khalili2024.demsph grain\n":
        "fix avx all ave/time 1 1 1 c_tx[5] c_tx[6] ave running start $(step+floor(v_nrelax/2)+1)\n",
    "unfix           hold\n":
        'print "expansion state: sigma1 $(f_avx[1]:%.8g) sigma_r $(f_avx[2]:%.8g)"\nunfix avx\n',
    "write_restart   consolidated.restart\n":
        "compute tpl all pair/local p1 p2 p3 p4\n"
        "compute tid all property/local patom1 patom2\n"
        "dump tcl all local 3 contacts.*.txt c_tid[1] c_tid[2] c_tpl[1] c_tpl[2] c_tpl[3] c_tpl[4]\n"
        "dump_modify tcl format float %.17g\n"
        "dump tst all custom 3 state.*.dump id type radius x y z fx fy fz d2_clump[1] d2_clump[2] "
        "d2_clump[3] d2_clump[4]\ndump_modify tst sort id format float %.17g\n"
        'fix tpr all print 3 "$(step) $(c_tx[1]:%.15g) $(c_tx[2]:%.15g) $(f_top[12]:%.15g) '
        '$(c_tx[14]:%.15g) $(c_tx[15]:%.15g)" file platens.txt screen no\n'
        f"run {NAVG}\nundump tcl\nundump tst\nunfix tpr\nuncompute tpl\nuncompute tid\n",
    "escapes $(v_esc)\"\n":
        "write_dump all custom final.dump id type x y z modify sort id format float %.17g\n",
}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    from demsph.specimen import make_specimen, write_specimen
    out = {}
    base = tmp_path_factory.mktemp("triaxial")
    clumps, nodes, info = make_specimen(200, 12.5e-3)
    for prep, name in (("grain_dense", "dense"), ("grain_loose", "loose")):
        wd = base / name
        wd.mkdir()
        write_specimen(wd / "data.specimen", clumps, nodes, info)
        text = (EXAMPLE / "in.triaxial_drained").read_text()
        for anchor, extra in EXTRA.items():
            assert anchor in text, anchor
            text = text.replace(anchor, anchor + extra, 1)
        log = run_lmp(text, wd, 2, variables={
            "data": "data.specimen", "nrow": info["nrow"], "ncol": info["ncol"], "first": info["first"],
            "H0": f"{info['H0']:.12g}", "prep": prep, "out": "tx.txt"}, timeout=900)
        out[name] = dict(log=log, tx=np.loadtxt(wd / "tx.txt"), dir=wd, info=info)
    return out


def _number(log, pattern):
    return float(re.search(pattern, log).group(1))


def bins(tx, edges=(0, 0.03, 0.06, 0.09, 0.12, 0.1501), col=3):
    ea, q = tx[:, 1], tx[:, col]
    return np.array([q[(ea >= a) & (ea < b)].mean() for a, b in zip(edges[:-1], edges[1:])])


def eta(tx):
    """Stress ratio of the grains, (sigma1 - sigma_r) / ((sigma1 + 2 sigma_r) / 3), with the
    radial stress measured from the grain contacts on the membrane (column 8): it removes the
    extra confinement the membrane adds while a dense specimen dilates (sigma_r up to 1.4 P
    at 15 % strain, examples/triaxial_drained/README.md)."""
    s1, sr = tx[:, 5], tx[:, 7]
    out = tx.copy()
    out[:, 3] = (s1 - sr) / ((s1 + 2 * sr) / 3)
    return out


def read_local(path):
    """A LAMMPS dump local file as an array (rows = entries)."""
    lines = pathlib.Path(path).read_text().splitlines()
    k = next(i for i, l in enumerate(lines) if l.startswith("ITEM: ENTRIES"))
    return np.array([[float(v) for v in l.split()] for l in lines[k + 1:]]).reshape(-1, len(lines[k].split()) - 2)


def grain_stress_snapshot(state, contacts, V, H, ztop, kn_platen=5e6):
    """Average stress tensor of the grain skeleton (compression positive) recomputed here from
    the contact forces alone: sigma = -(1/V) sum over grains g, contacts c of
    (x_c - x_g) (x) f_c (the Love-Weber average; it equals the boundary traction average when
    the grains are in equilibrium, in the time average when they vibrate).  Grain-grain
    contacts contribute -(x_j - x_i) (x) f_i (the contact point drops out); grain-membrane
    contacts (frictionless) act at the membrane particle's surface towards the nearer sphere
    of the clump; grain-platen contacts are recomputed here (frictionless, kn delta per sphere
    below the bottom / above the top platen).  Pair forces: single() through compute
    pair/local; V, H: compute triaxial, top platen position: fix wall/clump top.  Also the boundary form of the same
    average, -(1/V) sum over the boundary contacts of (x_c - x_0) (x) f_c (x_0 the specimen's
    centre), split into its platen and membrane parts: in equilibrium their sum equals sigma.
    Returns sigma, the net contact force on each grain, the platen forces found here (top,
    bottom) and the boundary parts (platens, membrane)."""
    ids = state["id"].astype(int)
    idx = np.full(ids.max() + 1, -1)
    idx[ids] = np.arange(len(ids))
    x = np.column_stack([state["x"], state["y"], state["z"]])
    e = np.column_stack([state["d2_clump[1]"], state["d2_clump[2]"], state["d2_clump[3]"]])
    a, rad, grain = state["d2_clump[4]"], state["radius"], state["type"] == 1
    sig = np.zeros((3, 3))
    bpl, bmb = np.zeros((3, 3)), np.zeros((3, 3))
    x0 = np.array([0.0, 0.0, ztop - 0.5 * H])
    F = np.zeros_like(x)
    for i, j, fx, fy, fz, _ in contacts:
        i, j, f = idx[int(i)], idx[int(j)], np.array([fx, fy, fz])
        if grain[i] and grain[j]:
            sig -= np.outer(x[j] - x[i], f)
            F[i] += f
            F[j] -= f
        elif grain[i] or grain[j]:
            g, mb, fg = (i, j, f) if grain[i] else (j, i, -f)
            s = min((x[g] + a[g] * e[g], x[g] - a[g] * e[g]), key=lambda p: np.linalg.norm(p - x[mb]))
            n = (s - x[mb]) / np.linalg.norm(s - x[mb])
            sig -= np.outer(x[mb] + rad[mb] * n - x[g], fg)
            bmb -= np.outer(x[mb] + rad[mb] * n - x0, fg)
            F[g] += fg
    ftop = fbot = 0.0
    zhat = np.array([0.0, 0.0, 1.0])
    for g in np.flatnonzero(grain):
        Rs = rad[g] - a[g]
        for s in (x[g] + a[g] * e[g], x[g] - a[g] * e[g]):
            for dlt, sign, zc in ((Rs - (s[2] - (ztop - H)), 1.0, -Rs), (s[2] + Rs - ztop, -1.0, Rs)):
                if dlt > 0:
                    f = sign * kn_platen * dlt * zhat
                    sig -= np.outer(s + zc * zhat - x[g], f)
                    bpl -= np.outer(s + zc * zhat - x0, f)
                    F[g] += f
                    if sign < 0:
                        ftop -= f[2]
                    else:
                        fbot += f[2]
    return sig / V, F[grain], (ftop, fbot), (bpl / V, bmb / V)


def grain_stress(r):
    """grain_stress_snapshot averaged over the NAVG steps after consolidation (every 3rd
    step); returns the mean sigma, the mean net force per grain, the largest relative
    mismatch of the platen forces found here against the fix's, the largest difference
    between the net contact force found here and the force LAMMPS put on each grain
    (relative to the mean contact force: every contact found, single() = compute()), and
    the mean magnitude of the pair contact forces, and the mean boundary parts (platens,
    membrane)."""
    rows = {int(row[0]): row[1:] for row in np.atleast_2d(np.loadtxt(r["dir"] / "platens.txt"))}
    sig, F, mism, fmag, ferr, bnd = [], [], 0.0, [], 0.0, []
    for step, (V, H, ztop, ftop_fix, fbot_fix) in rows.items():
        st = read_dump(r["dir"] / f"state.{step}.dump")
        c = read_local(r["dir"] / f"contacts.{step}.txt")
        s, f, (ftop, fbot), b = grain_stress_snapshot(st, c, V, H, ztop)
        sig.append(s)
        bnd.append(b)
        F.append(f)
        mism = max(mism, abs(ftop / ftop_fix - 1), abs(fbot / fbot_fix - 1))
        fmag.append(np.linalg.norm(c[:, 2:5], axis=1).mean())
        # LAMMPS's forces carry fix nve/clump's Cundall damping F - 0.7 |F| sign(v) (damp 0.7 of
        # the grains), per component: F (1 - 0.7) or F (1 + 0.7)
        g = st["type"] == 1
        fl = np.column_stack([st["fx"], st["fy"], st["fz"]])[g]
        ferr = max(ferr, np.minimum(np.abs(fl - 0.3 * f), np.abs(fl - 1.7 * f)).max() / fmag[-1])
    assert len(sig) == NAVG // 3
    return np.mean(sig, axis=0), np.mean(F, axis=0), mism, ferr, np.mean(fmag), np.mean(bnd, axis=0)


def test_radius_expansion_jams_only_with_friction(runs):
    """Radius expansion: the clumps grow to full size inside the held membrane between fixed
    platens, both specimens to the same porosity (0.4776 = 1 - N V_clump / V: bookkeeping of
    the fixed volume, not physics, checked only as the common starting point).  The physics:
    at this porosity, far above the porosity frictionless clumps jam at (the dense specimen
    consolidates to 0.30 without friction), a frictionless packing cannot carry a load: after
    relaxing, the dense preparation (mu = 0) has no stress on the platens nor on the
    membrane; the loose one (mu = 1.0) is jammed by friction at the same porosity and holds
    a stress on both (platens and membrane; thresholds 1 % and 3 % of P).  The stresses are
    time averages over the second half of the last relaxation (a frictionless packing has
    rattlers: single outputs of the dense one jump between 0 and 2-45 kPa as a grain hits a
    platen, and a snapshot read 1.7 kPa once).  Measured at 1.5e-6 s (22 Dec 2026): dense
    sigma1 359 Pa, sigma_r 283 Pa; loose 15.0 / 13.5 kPa.  On the code versions of issue 10
    (2e-6 s, snapshots): dense sigma1 0, sigma_r 0.6 / 62 / 145 Pa; loose sigma1 9.5 / 3.6 /
    12.9 kPa, sigma_r 12.7 / 12.8 / 18.8 kPa.  A
    contact law without friction (or without tangential spring) leaves the loose specimen
    unjammed as well, one with friction where mu = 0 jams the dense one."""
    state = {}
    for name, r in runs.items():
        n = _number(r["log"], r"radius expansion to D = \S+ \(\S+\): porosity ([0-9.]+)")
        m = re.search(r"(?m)^expansion state: sigma1 (\S+) sigma_r (\S+)", r["log"])
        state[name] = (n, float(m.group(1)), float(m.group(2)))
        print(name, "porosity, sigma1, sigma_r after the radius expansion:", state[name])
    assert state["dense"][0] == state["loose"][0] == pytest.approx(0.48, abs=0.005)
    assert abs(state["dense"][1]) < 0.01 * P and abs(state["dense"][2]) < 0.01 * P
    assert state["loose"][1] > 0.03 * P and state["loose"][2] > 0.03 * P


@pytest.fixture(scope="module")
def skeleton(runs):
    out = {}
    for name, r in runs.items():
        sig, F, mism, ferr, fmean, (bpl, bmb) = grain_stress(r)
        k = out[name] = dict(sig=sig, pm=np.trace(sig) / 3, sh=0.5 * (sig[0, 0] + sig[1, 1]), mism=mism,
                             ferr=ferr, res=np.median(np.linalg.norm(F, axis=1)) / fmean,
                             off=np.abs(sig - np.diag(np.diag(sig))).max(), bpl=bpl, bmb=bmb)
        print(name, "skeleton after consolidation: p' %.1f Pa, sigma_zz %.1f, sigma_h %.1f, off-diagonal "
              "%.1f; boundary form: sigma_zz %.1f from the platens + %.1f from the membrane, sigma_h "
              "%.1f; median net force / mean contact force %.3f, platen mismatch %.1e, net force vs "
              "LAMMPS %.1e" % (k["pm"], sig[2, 2], k["sh"], k["off"], bpl[2, 2], bmb[2, 2],
                               0.5 * (bmb[0, 0] + bmb[1, 1] + bpl[0, 0] + bpl[1, 1]), k["res"], mism, ferr))
    return out


def test_consolidation_skeleton_carries_the_confining_pressure(runs, skeleton):
    """After consolidation at P = 50 kPa (top platen on the stress servo, membrane at P): the
    grains' average stress tensor recomputed here from the contact forces (grain_stress:
    pair forces from single() through compute pair/local, platen contacts recomputed, no
    stress output of the fix; time average over 72 steps, the grains ring with a period of
    ~18 steps).  Checks: every force on the grains is accounted for (the net contact force
    found here equals LAMMPS's force on every grain to 1e-6 of the mean contact force, and
    the platen forces found here equal those of compute triaxial (from the walls) to 1e-6); the skeleton is in equilibrium
    (the Love-Weber average equals the boundary-traction average within 5 % of P in every
    component); the horizontal stress of the skeleton, the confining pressure transmitted by
    the membrane through the grain contacts, is P within 5 %; the tensor is axisymmetric
    (off-diagonal terms below 5 % of P); the fix's own mean effective stress from the
    contacts, (sigma1 + 2 sigma_r) / 3 with sigma_r of the middle half of the rows (time
    average over the second half of the stage), within 3.5 % of P.  sigma1 = P alone is the servo's
    target and is not tested.  The tolerance was 2 % with fix membrane/wall; over 8 packings
    that differ only in the rounding of H0 (the example's dense run, 9 to 17 digits of H0) that
    fix gave -2.02 to +2.08 % (mean -0.05 %, standard deviation 1.42 %) and the parts give
    -2.15 to +1.42 % (mean -0.13 %, sd 1.07 %; this packing -2.15 %): the same chaotic
    scatter, 2 % was within it.  Measured: sigma_h 51.9 / 51.5 kPa (dense / loose),
    Love-Weber minus boundary form up to 0.03 / 1.0 kPa (the loose specimen still creeps);
    net forces and platen forces to 2e-9 and 3e-10; with the membrane pressure set to 45 kPa
    (servo still at 50) sigma_h is 46.7 / 46.2 kPa and the test fails.  At 1.5e-6 s (the
    damped time-step guard, 22 Dec 2026) the fix's p' reads -2.6 % / +0.8 % (dense / loose,
    this fixture on 2 ranks) and -1.5 % / -3.0 % (the same packings on 1 rank): the middle-half
    radial stress 47.8-50.6 kPa while the whole membrane's is 51.7 kPa; hence 3.5 %."""
    for name, r in runs.items():
        k = skeleton[name]
        s1 = _number(r["log"], r"time averages over the last \S+ steps: sigma1 ([0-9.e+]+)")
        smid = _number(r["log"], r"sigma_r middle half ([0-9.e+]+)")
        print(name, "fix p' %.1f" % ((s1 + 2 * smid) / 3), "Love-Weber - boundary form (kPa):",
              np.round((k["sig"] - k["bpl"] - k["bmb"]) / 1e3, 3).tolist())
        assert k["ferr"] < 1e-6 and k["mism"] < 1e-6
        np.testing.assert_allclose(k["sig"], k["bpl"] + k["bmb"], rtol=0, atol=0.05 * P)
        assert k["sh"] == pytest.approx(P, rel=0.05)
        assert k["off"] < 0.05 * P
        assert (s1 + 2 * smid) / 3 == pytest.approx(P, rel=0.035)


@pytest.mark.xfail(strict=True, reason=(
    "the membrane carries axial load into the skeleton through the grain-node contacts "
    "(boundary form: 4-5 kPa of the grains' sigma_zz from the membrane contacts, dense and "
    "loose): the servo's sigma1 is not the skeleton's axial stress"))
def test_membrane_carries_no_axial_load_into_the_skeleton(skeleton):
    """Isotropic consolidation should leave the skeleton at p' = P with sigma_zz = sigma_h:
    the membrane is frictionless and should only press radially, so the axial part of the
    boundary form from the membrane contacts should vanish and the skeleton's sigma_zz be
    the platen stress.  Required: the membrane's axial share below 3 % of P and p' within 3 %
    of P, for both specimens.  Measured (boundary form about the specimen's centre): dense
    sigma_zz 55.0 kPa = 50.1 from the platens + 5.0 from the membrane contacts, sigma_h
    51.9, p' 52.9 kPa; loose sigma_zz 48.3 kPa (45.2 + 4.2, the platen forces top / bottom
    differ by the membrane's net axial force), sigma_h 51.5, p' 50.4 kPa (earlier code
    versions: membrane share 4.8-6.4 kPa dense, 5.0 loose):
    the membrane particles are spheres (0.87 mm) against 4.5 mm grains, so the contact
    normals tilt and the membrane, compressed axially with the specimen, loads the grains
    axially.  Strict xfail until the model is fixed
    (reported to the lead)."""
    for name, k in skeleton.items():
        assert abs(k["bmb"][2, 2]) < 0.03 * P, name
        assert k["pm"] == pytest.approx(P, rel=0.03), name


def local_escapes(dump, nrow, ncol, first):
    """Grains whose centre is beyond a platen, or farther from the axis than the membrane at
    its angle and height: the mean radius of the four nodes of the grid cell it lies in (the
    criterion of fix membrane/wall).  Returns (local escapes, grains beyond the mean radius of
    the rows at their height, the criterion of compute triaxial)."""
    d = read_dump(dump)
    ids = d["id"].astype(int)
    x = np.column_stack([d["x"], d["y"], d["z"]])
    mem = (ids >= first) & (ids < first + nrow * ncol)
    M = x[mem][np.argsort(ids[mem])].reshape(nrow, ncol, 3)
    rr, th = np.hypot(M[..., 0], M[..., 1]), np.arctan2(M[..., 1], M[..., 0])
    zb, zt = M[0, :, 2].mean(), M[-1, :, 2].mean()
    local = rowmean = 0
    for g in np.flatnonzero(d["type"] == 1):
        p = x[g]
        if not zb <= p[2] <= zt:
            local += 1
            rowmean += 1
            continue
        rf = (p[2] - zb) / (zt - zb) * (nrow - 1)
        r0 = min(nrow - 2, int(rf))
        w = rf - r0
        r = np.hypot(p[0], p[1])
        rowmean += r > (1 - w) * rr[r0].mean() + w * rr[r0 + 1].mean()
        # the column pair whose angles bracket the grain's (row r0)
        c0 = int(np.floor(np.mod(np.arctan2(p[1], p[0]) - th[r0, 0], 2 * np.pi) / (2 * np.pi / ncol))) % ncol
        c1 = (c0 + 1) % ncol
        local += r > 0.25 * (rr[r0, c0] + rr[r0, c1] + rr[r0 + 1, c0] + rr[r0 + 1, c1])
    return local, rowmean


def test_no_grain_escapes_up_to_15_percent_axial_strain(runs):
    """No grain gets through the membrane or past a platen up to 15 % axial strain, checked
    at the end against the membrane cell each grain lies in (local_escapes; the criterion of
    fix membrane/wall, whose count this test required to be 0 at every output), and compute
    triaxial's count (column 10 of the output: outside the circle of the row polygon's area
    about its centroid) is 0 at every output.  Its first criterion (the mean radius of the
    rows about the fixed axis) counted grains inside the membrane once a dense specimen
    sheared along a band and its cross-sections shifted off the axis (1.9 mm in the example,
    2 grains from 9 % axial strain, each 2.5 mm inside the membrane); that count is printed."""
    for name, r in runs.items():
        tx, info = r["tx"], r["info"]
        assert tx[-1, 1] > 0.145
        local, rowmean = local_escapes(r["dir"] / "final.dump", info["nrow"], info["ncol"], info["first"])
        print(name, "escapes: local", local, "beyond the rows' mean radius about the axis", rowmean,
              "compute triaxial, max over the run", tx[:, 9].max())
        assert local == 0
        assert tx[:, 9].max() == 0


def test_dense_specimen_peaks_softens_and_dilates(runs):
    """Dense (prepared without friction): the grains' stress ratio eta (bin means over 3 % of
    strain) has its maximum before 9 % axial strain, and the mean over 9-15 % is more than
    5 % below it (softening); the specimen dilates from the start (eps_v < -1 % at 2 %,
    < -5 % at the end).  Measured on four packings: peak / late mean 1.21, 1.11, 1.10 and
    1.22 (the example's: eta 1.54/1.56/1.52/1.33/1.23); eps_v -1.9 % at 2 % and -8.0 % at
    15 % (example)."""
    tx = runs["dense"]["tx"]
    b = bins(eta(tx))
    print("dense eta bins:", b, "q bins:", bins(tx), "eps_v(2%):", np.interp(0.02, tx[:, 1], tx[:, 2]),
          "end:", tx[-1, 2])
    assert b[:3].max() > 1.05 * b[3:].mean()
    assert np.argmax(b) < 3
    assert np.interp(0.02, tx[:, 1], tx[:, 2]) < -0.01
    assert tx[-1, 2] < -0.05


def test_loose_specimen_contracts_without_a_peak(runs):
    """Loose (prepared with friction 1.0): the specimen contracts (eps_v > +0.5 % at 5 %;
    measured +1.7 to +2.1 % on four packings) and does not soften beyond the scatter: the
    mean of eta over 9-15 % is at least 0.85 of its largest bin before 9 % (single 3 % bins
    scatter by about 10 % with 200 clumps), and it starts well below the dense one.  Measured
    at 1.5e-6 s (22 Dec 2026): this fixture 0.88 (eps_v(5 %) +0.8 %), the same packing on 1
    rank 1.10 (+1.5 %), with mu 0.25 / 1.0 in shearing 0.95 / 0.99; the dense specimens
    0.75-0.89.  At 2e-6 s (jittering grains, bench/RESULTS_dt_sweep.md): 1.28, 1.26, 1.02 and
    0.93 on four packings, eps_v +1.7 to +2.1 %."""
    tx = runs["loose"]["tx"]
    b = bins(eta(tx))
    print("loose eta bins:", b, "eps_v(5%):", np.interp(0.05, tx[:, 1], tx[:, 2]))
    assert np.interp(0.05, tx[:, 1], tx[:, 2]) > 0.005
    assert b[3:].mean() >= 0.85 * b[:3].max()
    assert b[0] < 0.8 * bins(eta(runs["dense"]["tx"]))[0]


def test_dense_and_loose_approach_a_common_critical_state(runs):
    """Towards the critical state the stress ratios converge: the gap between dense and loose
    eta at 12-15 % strain is less than half the gap in the first 3 %; their mean, the
    critical-state estimate M, lies between 0.85 and 1.35 (critical-state friction angles
    22-33 degrees, sin phi = 3 M / (6 + M)), and each lies between 0.8 and 1.5.  The band is
    set by shearing this test packing (200 clumps, the fixture's preparation) with the
    grains' contact friction changed after the preparation (the example's pair_coeff), at
    1.5e-6 s (22 Dec 2026), eta at 12-15 % dense / loose (mean): mu = 0.5 (the material)
    1.06 / 0.86 (0.96) on 2 ranks, 1.31 / 1.07 (1.19) on 1 rank; mu = 0.25 1.09 / 0.90
    (0.99); mu = 1.0 1.40 / 1.16 (1.28); gap ratios 0.24-0.31.  With 200 clumps the chaotic
    scatter (0.96 against 1.19 for one packing on 1 and 2 ranks) is larger than the effect of
    halving or doubling the friction, so this test no longer tells those apart (it did at 2e-6
    s, where the jittering grains gave 1.05-1.17 for mu 0.5, 0.91-0.99 for 0.25, 1.44-1.46 for
    1.0, bench/RESULTS_dt_sweep.md); it fails for a contact law with the friction ignored or
    without the tangential spring (0.59 at 1.5e-6 s, 0.53 at 2e-6 s: identical trajectories for mu = 0 and
    kt = 0), and mu >= 2 (no effective Coulomb cap) stops with a membrane node lost at the
    first step of the frictional stage."""
    d, l = bins(eta(runs["dense"]["tx"])), bins(eta(runs["loose"]["tx"]))
    print("eta dense", d, "loose", l, "critical-state mean", 0.5 * (d[-1] + l[-1]))
    assert abs(d[-1] - l[-1]) < 0.5 * abs(d[0] - l[0])
    assert 0.85 < 0.5 * (d[-1] + l[-1]) < 1.35
    assert 0.8 < d[-1] < 1.5 and 0.8 < l[-1] < 1.5


SHEAR = r"""
read_restart {restart}
fix             cl all property/atom d2_clump 4 ghost yes
comm_modify     vel yes cutoff 8e-3
neighbor        0.5e-3 bin
neigh_modify    exclude type 2 2
fix             bot grains wall/clump file khalili2024.demsph grain zplane 0 NULL friction no
fix             top grains wall/clump file khalili2024.demsph grain zplane NULL {H0} friction no &
                motion velocity -0.05
fix             mb memb membrane grid {nrow} {ncol} {first} axis 0 0 pressure 50e3 &
                kspring 3000 tension 0.1 walls bot top
compute         tx grains triaxial membrane mb walls bot top
variable        q equal c_tx[5]-50e3
fix             {gid} grains nve/clump {gdamp}
fix             {mid} memb nve/clump {mdamp}
{modify}
timestep        2e-6
thermo_style    custom step c_tx[2] v_q f_top[12] c_tx[4] c_tx[6] ke
thermo_modify   format float %.15g
thermo          {nthermo}
run             {n}
{after}
write_dump      all custom out.dump id x y z vx vy vz modify sort id format float %.17g
"""
DAMPED = dict(gid="ig", gdamp="damp 0.7", mid="im", mdamp="damp 0.1")   # the example's shearing
# no Cundall damping (conservative but for Coulomb sliding): slower divergence.  New fix IDs:
# the restart holds the damped integrators' per-atom damping signs under ig / im, which an
# undamped fix nve/clump of the same ID must not get (it has no array for them)
UNDAMPED = dict(gid="igu", gdamp="", mid="imu", mdamp="")


def _shear(wd, r, restart, n, nprocs=1, modify="", after="",
           damping=DAMPED, nthermo=0):
    info = r["info"]
    inp = SHEAR.format(restart=restart, nrow=info["nrow"], ncol=info["ncol"], first=info["first"],
                       H0=info["H0"], modify=modify, n=n, after=after, nthermo=nthermo, **damping)
    log = run_lmp(inp, wd, nprocs)
    return read_dump(wd / "out.dump"), log


def _stats(log):
    """Time statistics of a shearing run's thermo rows: mean q, mean radial stress from the
    contacts, mean kinetic energy, and eps_v at the end."""
    from conftest import parse_thermo
    rows = [row for row in parse_thermo(log) if "v_q" in row][1:]
    col = lambda k: np.array([row[k] for row in rows])
    return dict(q=col("v_q").mean(), sr=col("c_tx[6]").mean(), ke=col("KinEng").mean(),
                ev=col("c_tx[4]")[-1], n=len(rows))


def test_mpi_one_and_two_ranks_agree(runs, tmp_path):
    """Shearing from the consolidated dense specimen on 1 and 2 ranks (grain contacts, membrane
    forces with ghost grid neighbours, platen forces, global sums), two horizons.

    (1) Trajectories, 400 steps without Cundall damping (grains and membrane): positions agree
    to 1e-9 m and velocities to 1e-4 of the largest.  The two runs sum ghost forces in a
    different order and round-off grows chaotically: with damping (which switches with the
    sign of each velocity) ~x2 per step, so only ~10 steps stay comparable; without it
    ~x150 per 200 steps.  Measured (max over atoms): 7.7e-16 m / 5.8e-10 after 200 steps,
    3.4e-13 m / 5.7e-8 after 400, 5e-11 m after 600, 1e-8 m after 800, 1e-6 m after 1000
    (1.3e-11 m / 1.5e-6 after 400 steps with the example's dtsafety 0.8 version).  Without
    the forward communication of the ghost clumps' axes: 7.1e-6 m / 0.31 after 400 steps.

    (2) Statistics, 3000 steps (0.6 % axial strain) with the example's damping: trajectories
    have parted (> 1e-7 m), so the comparison is of time averages over the run (thermo every
    20 steps): q within 5 %, radial stress from the contacts within 2 %, kinetic energy
    within 5 %, eps_v at the end within 3e-4.  Tolerances: 1 vs 2 ranks measured 1.0 %,
    0.40 %, 0.1 % and 1.4e-5 (0.6 %, 0.05 %, 0.05 %, 3.2e-5 on a later code version);
    without the global sum of the platen and radial forces q on 2 ranks is -50 kPa.  A chaos
    control (1 rank, platen speed changed by 2e-7
    relative) differs from the 1-rank run by 1.6 %, 0.1 %, 0.8 % and 9.5e-5 - the
    tolerances are ~3x the chaotic scatter.  A missing global sum or a rank-dependent force
    shifts these by far more."""
    rs = runs["dense"]["dir"] / "consolidated.restart"
    traj, stats = [], []
    for npr in (1, 2):
        for tag, n, damping, nthermo in (("u", 400, UNDAMPED, 0), ("d", 3000, DAMPED, 20)):
            wd = tmp_path / f"{tag}{npr}"
            wd.mkdir()
            shutil.copy(rs, wd / "c.restart")
            d, log = _shear(wd, runs["dense"], "c.restart", n, npr, damping=damping, nthermo=nthermo)
            (traj if tag == "u" else stats).append(d if tag == "u" else (d, _stats(log)))
    dx = max(np.abs(traj[1][k] - traj[0][k]).max() for k in ("x", "y", "z"))
    vmax = max(np.abs(traj[0][k]).max() for k in ("vx", "vy", "vz"))
    dv = max(np.abs(traj[1][k] - traj[0][k]).max() for k in ("vx", "vy", "vz")) / vmax
    (d1, s1), (d2, s2) = stats
    print("400 undamped steps: dx %.2e m, dv/vmax %.2e" % (dx, dv))
    print("3000 damped steps, 1 rank:", s1, "\n                   2 ranks:", s2,
          "\n trajectories parted by %.2e m" % max(np.abs(d2[k] - d1[k]).max() for k in ("x", "y", "z")))
    assert dx < 1e-9 and dv < 1e-4
    assert np.abs(traj[0]["vz"]).max() > 1e-3    # the specimen is really being sheared
    assert s1["n"] == s2["n"] == 150
    assert s2["q"] == pytest.approx(s1["q"], rel=0.05)
    assert s2["sr"] == pytest.approx(s1["sr"], rel=0.02)
    assert s2["ke"] == pytest.approx(s1["ke"], rel=0.05)
    assert s2["ev"] == pytest.approx(s1["ev"], abs=3e-4)
    assert s1["q"] > 2 * abs(s1["q"] - s2["q"]) and s1["q"] > 1e5   # sheared: q ~ 250 kPa


def test_restart_in_the_middle_of_shearing_continues_identically(runs, tmp_path):
    """Shearing 100 steps, write_restart, then 1000 more (with the example's damping, 0.2 %
    axial strain), against read_restart + 1000 steps, on 1 rank, and the same over 500 steps
    on 2 ranks: bit-identical positions and velocities (platen position and velocity, mode,
    reference, ring rest lengths from the fix's restart data; contact history from the
    pair's).  With the parts: the wall positions from fix wall/clump's restart data, the top
    wall's velocity from its command (motion velocity -0.05, as in the first run), the strains'
    reference of compute triaxial at its first invocation; fix membrane (rest follow) has no
    state.  Measured with fix membrane/wall: differences exactly 0 after 10, 300 and 1000
    steps, damped or not.
    Any lost or altered state, even a round-off difference, would be amplified ~x2 per step
    by the damped dynamics (see the MPI test), so equality over 1000 steps is the check."""
    from conftest import parse_thermo
    rs = runs["dense"]["dir"] / "consolidated.restart"
    for npr, n in ((1, 1000), (2, 500)):
        a = tmp_path / f"a{npr}"
        a.mkdir()
        shutil.copy(rs, a / "c.restart")
        ref, _ = _shear(a, runs["dense"], "c.restart", 100, npr, after=f"write_restart mid.restart\nrun {n}")
        out, log = _shear(a, runs["dense"], "mid.restart", n, npr, modify="")
        for key in ("x", "y", "z", "vx", "vy", "vz"):
            np.testing.assert_array_equal(out[key], ref[key], err_msg=f"{key} on {npr} ranks")
        # the top platen moves from its restored position at -0.05 m/s: -0.05 m/s x n steps
        rows = [r for r in parse_thermo(log) if "f_top[12]" in r]
        assert rows[-1]["f_top[12]"] - rows[0]["f_top[12]"] == pytest.approx(-0.05 * n * 2e-6, rel=1e-9)
