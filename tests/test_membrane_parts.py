"""fix membrane + fix wall/clump + compute triaxial (the parts of issue 11) against the
retired fix membrane/wall and against closed forms (doc/fix_membrane.rst,
doc/compute_triaxial.rst).

Equivalence: the quick specimen of tests/test_triaxial.py (demsph.specimen, 200 clumps) with
the clumps set to 3.6 mm (overlapping: the grains push on the membrane and the platens from
the first step), confining pressure 50 kPa, top platen servo-controlled to 50 kPa, run
(a) with fix membrane/wall and (b) with fix membrane + two frictionless zplane walls of fix
wall/clump (bottom fixed, top servo with the area V/H of compute triaxial) + compute
triaxial.  fix membrane/wall has been deleted: run (a) is kept as its thermo output, OLD
below (the command OLD_COMMAND, recorded with the build of git commit fdc97a8, 1 rank,
thermo format %.17g), and run (b) is compared with it at the tolerances the test had while
both fixes existed.  The physics is the same (frictionless platens of the grain material without
dashpot, the same servo law, area and feed-forward), so the runs agree to round-off,
which the chaotic grains amplify (measured over 400 steps: V 2e-10, H 0, sigma_r 2e-6
relative).  The grains are undamped here: Cundall damping uses the sign of each velocity
and spin component, and a spin of 1e-14 rad/s whose sign differs in the last bit changes
that grain's damped torque by 2 x 0.7 |torque| at once (measured: the damped runs part after
3 steps, then agree only statistically).  The membrane nodes keep their damping."""
import numpy as np
import pytest

from conftest import parse_thermo, read_dump, run_lmp
from test_membrane import DM, H, NCOL, NROW, RC, R_IN, polygon_cylinder, write_scene

P = 50e3

HEAD = r"""
units si
atom_style sphere
atom_modify map array
boundary f f f
newton on
comm_modify vel yes cutoff 8e-3
fix cl all property/atom d2_clump 4 ghost yes
read_data data.specimen fix cl NULL Clumps
group grains type 1
group memb type 2
set_clump grains diameter 3.6e-3 overlap 0.8 material khalili2024.demsph grain
set type 2 density 5e5
pair_style granular/clump dtsafety 0.8
pair_coeff * * file khalili2024.demsph grain membrane
neighbor 0.5e-3 bin
neigh_modify exclude type 2 2
timestep 2e-6
"""
MEM = "pressure 50e3 kspring 3000 tension 0.1 damping 10"
OLD_COMMAND = (f"fix mw memb membrane/wall grid ${{nrow}} ${{ncol}} ${{first}} axis 0 0 {MEM} platens 0 ${{H0}} "
               "grains grains material khalili2024.demsph grain top servo 50e3 0.5 0.05\n")
NEW = ("fix bot grains wall/clump file khalili2024.demsph grain zplane 0 NULL friction no\n"
       "fix top grains wall/clump file khalili2024.demsph grain zplane NULL ${H0} friction no "
       "motion servo 50e3 0.5 0.05 area v_A\n"
       f"fix mb memb membrane grid ${{nrow}} ${{ncol}} ${{first}} axis 0 0 {MEM} walls bot top\n"
       "compute tx grains triaxial membrane mb walls bot top\n"
       "variable A equal c_tx\n")
INTEG = "fix ig grains nve/clump damp 0.0\nfix im memb nve/clump damp 0.7\n"
FMT = "thermo_modify format float %.17g\nthermo 100\n"
# run (a): HEAD + OLD_COMMAND + INTEG + "thermo_style custom step f_mw[1] f_mw[2] f_mw[5]
# f_mw[12] f_mw[16] ..." + FMT + "run 400" with fix membrane/wall (git commit fdc97a8): V, H,
# sigma1, radial stress from the contacts (rows 1 .. NROW-2) and over the middle half
OLD = [
    {"Step": 0.0, "f_mw[1]": 2.3672984891744016e-05, "f_mw[2]": 0.048450461538461526, "f_mw[5]": 2538553.7066625366, "f_mw[12]": 655037.8697928651, "f_mw[16]": 672305.5749591542},
    {"Step": 100.0, "f_mw[1]": 2.387262721106281e-05, "f_mw[2]": 0.04845606153846169, "f_mw[5]": 366947.42409986805, "f_mw[12]": 544231.2511849062, "f_mw[16]": 296317.1168332462},
    {"Step": 200.0, "f_mw[1]": 2.3972835505329585e-05, "f_mw[2]": 0.048455261538461664, "f_mw[5]": 0.0, "f_mw[12]": 364661.2375450188, "f_mw[16]": 200368.8345336494},
    {"Step": 300.0, "f_mw[1]": 2.3992391072601477e-05, "f_mw[2]": 0.04845226153846158, "f_mw[5]": 0.0, "f_mw[12]": 104626.73878556931, "f_mw[16]": 194308.79887496016},
    {"Step": 400.0, "f_mw[1]": 2.397901748882901e-05, "f_mw[2]": 0.04844846153846147, "f_mw[5]": 0.0, "f_mw[12]": 36378.936175172625, "f_mw[16]": 0.0},
]
OUT_NEW = ("thermo_style custom step c_tx c_tx[1] c_tx[2] c_tx[5] c_tx[6] c_tx[12] c_tx[14] f_top[15] "
           "c_tx[7] c_tx[8] c_tx[10] c_tx[11] c_tx[3] c_tx[4]\n" + FMT)


@pytest.fixture(scope="module")
def specimen(tmp_path_factory):
    from demsph.specimen import make_specimen, write_specimen
    d = tmp_path_factory.mktemp("parts")
    clumps, nodes, info = make_specimen(200, 12.5e-3)
    write_specimen(d / "data.specimen", clumps, nodes, info)
    var = {"nrow": info["nrow"], "ncol": info["ncol"], "first": info["first"], "H0": f"{info['H0']:.17g}"}
    return d, var


def run(specimen, tmp_path, body, nprocs=1):
    d, var = specimen
    (tmp_path / "data.specimen").write_text((d / "data.specimen").read_text())
    return run_lmp(HEAD + body, tmp_path, nprocs, variables=var)


def rows(log, key):
    return [r for r in parse_thermo(log) if key in r]


@pytest.fixture(scope="module")
def pair_of_runs(specimen, tmp_path_factory):
    b = run(specimen, tmp_path_factory.mktemp("b"), NEW + INTEG + OUT_NEW + "run 400\n")
    return OLD, rows(b, "c_tx[1]")


def test_parts_agree_with_membrane_wall(pair_of_runs):
    """Volume, height, sigma1, radial stress from the contacts (all rows and middle half),
    p' = (sigma1 + 2 sigma_r)/3, over 400 steps of consolidation, against fix membrane/wall's
    recorded output OLD (measured while both fixes existed: V 2e-10, H 0, sigma_r 2e-6
    relative)."""
    ra, rb = pair_of_runs
    assert len(ra) == len(rb) == 5
    for a, b in zip(ra, rb):
        assert int(a["Step"]) == int(b["Step"])
        print(int(a["Step"]), [f"{(b[kb] - a[ka]) / max(abs(a[ka]), 1e-300):.1e}" for ka, kb in
                               (("f_mw[1]", "c_tx[1]"), ("f_mw[5]", "c_tx[5]"), ("f_mw[12]", "c_tx[6]"))])
        assert b["c_tx[1]"] == pytest.approx(a["f_mw[1]"], rel=1e-8)
        assert b["c_tx[2]"] == pytest.approx(a["f_mw[2]"], rel=1e-12)
        assert b["c_tx[5]"] == pytest.approx(a["f_mw[5]"], rel=1e-4, abs=1e-6 * P)
        assert b["c_tx[6]"] == pytest.approx(a["f_mw[12]"], rel=1e-4, abs=1e-6 * P)
        assert b["c_tx[12]"] == pytest.approx(a["f_mw[16]"], rel=1e-4, abs=1e-6 * P)
        pa = (a["f_mw[5]"] + 2 * a["f_mw[12]"]) / 3
        assert b["c_tx[8]"] == pytest.approx(pa, rel=1e-4, abs=1e-6 * P)
    # the contacts really load both boundaries at some point
    assert max(r["c_tx[6]"] for r in rb) > P and max(r["c_tx[5]"] for r in rb) > P


def test_sigma1_is_the_wall_force_over_the_mean_cross_section(pair_of_runs):
    """sigma1 = F_top / (V / H) exactly, the area output is V / H, q = sigma1 - sigma_r,
    eps_a and eps_v from the first invocation, no escapes."""
    _, rb = pair_of_runs
    for r in rb:
        A = r["c_tx[1]"] / r["c_tx[2]"]
        assert r["c_tx[11]"] == pytest.approx(A, rel=1e-15)
        assert r["c_tx"] == r["c_tx[11]"]
        assert r["c_tx[14]"] == r["f_top[15]"]
        assert r["c_tx[5]"] == pytest.approx(r["f_top[15]"] / A, rel=1e-15, abs=1e-300)
        assert r["c_tx[7]"] == pytest.approx(r["c_tx[5]"] - r["c_tx[6]"], rel=1e-15, abs=1e-9)
        assert r["c_tx[10]"] == 0
    assert rb[0]["c_tx[3]"] == 0 and rb[0]["c_tx[4]"] == 0
    assert rb[-1]["c_tx[3]"] == pytest.approx(1 - rb[-1]["c_tx[2]"] / rb[0]["c_tx[2]"], rel=1e-12)
    assert rb[-1]["c_tx[4]"] == pytest.approx(1 - rb[-1]["c_tx[1]"] / rb[0]["c_tx[1]"], rel=1e-12)


def test_one_and_two_ranks_agree(specimen, tmp_path, pair_of_runs):
    """The same run (b) on 2 ranks over 400 steps: round-off of the sums only."""
    _, rb1 = pair_of_runs
    rb2 = rows(run(specimen, tmp_path, NEW + INTEG + OUT_NEW + "run 400\n", 2), "c_tx[1]")
    for r1, r2 in zip(rb1, rb2):
        assert r2["c_tx[1]"] == pytest.approx(r1["c_tx[1]"], rel=1e-8)
        assert r2["c_tx[2]"] == pytest.approx(r1["c_tx[2]"], rel=1e-12)
        for k in ("c_tx[5]", "c_tx[6]", "c_tx[12]"):
            assert r2[k] == pytest.approx(r1[k], rel=1e-4, abs=1e-6 * P)


def test_restart_continues_the_run(specimen, tmp_path):
    """run 200, write_restart, read it with the same commands, run 200: the state at step 400
    is that of "run 200; run 200" in one input (the wall positions and servo velocity come
    from the restart file, the membrane's settings from the command).  Note: "run 200; run
    200" differs from "run 400" by 2e-5 in V here, with fix membrane/wall as with the parts
    (the same value to 1e-9: a behaviour of the run boundary outside these styles)."""
    ref = rows(run(specimen, tmp_path, NEW + INTEG + OUT_NEW + "run 200\nrun 200\n"), "c_tx[1]")
    run(specimen, tmp_path, NEW + INTEG + OUT_NEW + "run 200\nwrite_restart r.restart\n")
    d, var = specimen
    text = (HEAD.split("fix cl")[0] + "read_restart r.restart\nfix cl all property/atom d2_clump 4 ghost yes\n"
            "comm_modify vel yes cutoff 8e-3\ngroup grains type 1\ngroup memb type 2\n"
            "pair_style granular/clump dtsafety 0.8\npair_coeff * * file khalili2024.demsph grain membrane\n"
            "neighbor 0.5e-3 bin\nneigh_modify exclude type 2 2\ntimestep 2e-6\n" + NEW + INTEG + OUT_NEW + "run 200\n")
    text = text.replace("compute tx grains triaxial membrane mb walls bot top",
                        f"compute tx grains triaxial membrane mb walls bot top reference {ref[0]['c_tx[1]']!r} "
                        f"{ref[0]['c_tx[2]']!r}")
    log = run_lmp(text, tmp_path, 1, variables=var)
    last, want = rows(log, "c_tx[1]")[-1], ref[-1]
    assert int(last["Step"]) == int(want["Step"]) == 400
    print({k: (last[k], want[k]) for k in ("c_tx[1]", "c_tx[2]", "c_tx[6]", "c_tx[4]")})
    assert last["c_tx[1]"] == pytest.approx(want["c_tx[1]"], rel=1e-9)
    assert last["c_tx[2]"] == pytest.approx(want["c_tx[2]"], rel=1e-12)
    assert last["c_tx[6]"] == pytest.approx(want["c_tx[6]"], rel=1e-5, abs=1e-6 * P)
    assert last["c_tx[4]"] == pytest.approx(want["c_tx[4]"], rel=1e-6, abs=1e-12)


# ------------------------------------------------------------------ the membrane alone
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
neigh_modify exclude type 2 2
fix bot grains wall/clump file khalili2024.demsph grain zplane 0 NULL friction no
fix top grains wall/clump file khalili2024.demsph grain zplane NULL 0.048 friction no
"""
FIXMB = "fix mb memb membrane grid 28 45 1 axis 0 0 pressure {p} kspring 3000 walls bot top\n"
CTX = ("compute tx grains triaxial membrane mb walls bot top\n"
       "thermo_style custom step c_tx[1] c_tx[2] c_tx[10] c_tx[13]\nthermo_modify format float %.17g\n")


def scene(tmp_path, body, grains=(), nprocs=1):
    write_scene(tmp_path / "scene.data", grains)
    return run_lmp(SCENE + body, tmp_path, nprocs)


@pytest.mark.parametrize("boundary", ["f f f", "p p f"])
def test_volume_of_the_undeformed_membrane_is_the_polygonal_prism(tmp_path, boundary):
    """Also in a box periodic in x and y (the per-atom path with closest_image)."""
    write_scene(tmp_path / "scene.data")
    log = run_lmp(SCENE.replace("boundary f f f", f"boundary {boundary}") + FIXMB.format(p=50e3) + CTX
                  + "run 0\n", tmp_path)
    r = rows(log, "c_tx[1]")[-1]
    assert r["c_tx[1]"] == pytest.approx(polygon_cylinder(RC, NCOL, H, 0.5 * DM), rel=1e-12)
    assert r["c_tx[2]"] == pytest.approx(H, rel=1e-14)
    assert r["c_tx[13]"] == 50e3


@pytest.mark.parametrize("half", [14.5e-3, 14.0e-3])
def test_membrane_in_a_tight_periodic_box(tmp_path, half):
    """A box periodic in x and y of side 2 * half around the membrane (centre radius RC =
    12.935 mm): each node is taken as its image nearest the axis, right while every node is
    within half a box length of the axis; the rule checked is RC < 0.45 L.  L = 29 mm
    (0.45 L = 13.05 mm): the volume is the polygonal prism's to 1e-12; L = 28 mm (12.6 mm):
    an error naming the limit."""
    write_scene(tmp_path / "scene.data")
    box = (f"change_box all x final {-half} {half} y final {-half} {half} units box\n")
    text = (SCENE.replace("boundary f f f", "boundary p p f").replace("group memb type 2", box + "group memb type 2")
            + FIXMB.format(p=50e3) + CTX + "run 0\n")
    if RC < 0.45 * 2 * half:
        r = rows(run_lmp(text, tmp_path), "c_tx[1]")[-1]
        assert r["c_tx[1]"] == pytest.approx(polygon_cylinder(RC, NCOL, H, 0.5 * DM), rel=1e-12)
    else:
        with pytest.raises(RuntimeError) as e:
            run_lmp(text, tmp_path)
        assert "must stay within 0.45 of a periodic box length" in str(e.value)


@pytest.mark.parametrize("boundary", ["f f f", "p p f"])
def test_pressure_on_an_empty_membrane(tmp_path, boundary):
    """Without grains: every interior node gets -P A (RC - r_m)/RC along the outward radius
    (A = RC sin(2 pi/n) dz, as fix membrane/wall), end rows half of it and nothing axially;
    the membrane then deflates (V falls) under P and stays put without pressure."""
    body = (FIXMB.format(p=50e3) + "fix im memb nve/clump\ntimestep 2e-6\n" + CTX + "thermo 100\nrun 0\n"
            "write_dump memb custom f.dump id x y z fx fy fz modify sort id format float %.17g\nrun 300\n")
    write_scene(tmp_path / "scene.data")
    log = run_lmp(SCENE.replace("boundary f f f", f"boundary {boundary}") + body, tmp_path)
    d = read_dump(tmp_path / "f.dump")
    r = np.hypot(d["x"], d["y"])
    fr = (d["fx"] * d["x"] + d["fy"] * d["y"]) / r
    row = (d["id"] - 1) // NCOL
    A = RC * np.sin(2 * np.pi / NCOL) * H / (NROW - 1) * (RC - 0.5 * DM) / RC
    inner = (row > 0) & (row < NROW - 1)
    np.testing.assert_allclose(fr[inner], -50e3 * A, rtol=1e-9)
    np.testing.assert_allclose(d["fz"][inner], 0.0, atol=1e-9 * 50e3 * A)
    np.testing.assert_allclose(fr[~inner], -0.5 * 50e3 * A, rtol=1e-9)
    np.testing.assert_allclose(d["fz"][~inner], 0.0, atol=0)
    V = [x["c_tx[1]"] for x in rows(log, "c_tx[1]")]
    assert V[-1] < 0.99 * V[0] and all(b < a for a, b in zip(V[1:], V[2:]))
    log0 = scene(tmp_path, FIXMB.format(p=0) + "fix im memb nve/clump\ntimestep 2e-6\n" + CTX + "run 300\n")
    V0 = [x["c_tx[1]"] for x in rows(log0, "c_tx[1]")]
    assert V0[-1] == pytest.approx(V0[0], rel=1e-9)


def test_escapes_are_counted(tmp_path):
    """A clump outside the membrane and one above the top wall are counted; one inside is not."""
    g = [(0.0, 0.0, 0.024, 4.5e-3, 0.45e-3, 0, 0, 1),       # inside
         (0.0, 0.02, 0.024, 4.5e-3, 0.45e-3, 0, 0, 1),      # outside the membrane
         (0.0, 0.0, 0.055, 4.5e-3, 0.45e-3, 0, 0, 1)]       # above the top wall
    log = scene(tmp_path, FIXMB.format(p=50e3) + CTX + "run 0\n", grains=g)
    assert rows(log, "c_tx[1]")[-1]["c_tx[10]"] == 2


def test_escapes_follow_a_membrane_off_the_axis(tmp_path):
    """The membrane shifted 3 mm off the axis (as the cross-sections of a specimen shearing
    along a band do): a grain 2.5 mm inside the membrane on the +x side (0.5 mm farther from
    the axis than the membrane's radius) is not an escape; one 1 mm outside on the -x side
    is.  Criterion (doc/compute_triaxial.rst): outside the circle with the row polygon's
    area about its centroid."""
    s = 3e-3
    g = [(s + RC - 2.5e-3, 0.0, 0.024, 4.5e-3, 0.45e-3, 0, 0, 1),    # inside, beyond RC from the axis
         (s - RC - 1e-3, 0.0, 0.024, 4.5e-3, 0.45e-3, 0, 0, 1)]      # outside
    log = scene(tmp_path, f"displace_atoms memb move {s} 0 0\n" + FIXMB.format(p=50e3) + CTX + "run 0\n", grains=g)
    assert rows(log, "c_tx[1]")[-1]["c_tx[10]"] == 1


def test_area_variable_drives_the_servo(tmp_path):
    """fix wall/clump area v_name: a clump pressing on the top wall by delta = 1e-5 m gives
    the stress output kn delta / A with A from the equal-style variable (and, changing the
    variable, the new A at the next step); the servo moves the wall up (stress > target)."""
    R, a, delta = 2.25e-3, 0.45e-3, 1e-5
    g = [(0.0, 0.0, 0.03 - R + delta - a, 4.5e-3, a, 0, 0, 1)]
    body = ("variable A equal 2.5e-3\n"
            "fix w grains wall/clump file khalili2024.demsph grain zplane NULL 0.03 motion servo 1e3 0.5 0.01 area v_A\n"
            "thermo_style custom step f_w[12] f_w[13] f_w[15] f_w[16]\nthermo_modify format float %.17g\nrun 0\n"
            "variable A equal 5e-3\nrun 0\n")
    write_scene(tmp_path / "scene.data", g)
    log = run_lmp(SCENE.split("fix bot")[0] + body, tmp_path)
    r = rows(log, "f_w[12]")
    assert r[0]["f_w[15]"] == pytest.approx(5e6 * delta, rel=1e-9)
    assert r[0]["f_w[16]"] == pytest.approx(5e6 * delta / 2.5e-3, rel=1e-9)
    assert r[-1]["f_w[16]"] == pytest.approx(5e6 * delta / 5e-3, rel=1e-9)
    assert r[0]["f_w[13]"] > 0


@pytest.mark.parametrize("line,msg", [
    ("fix mb memb membrane axis 0 0 pressure 1 kspring 1 walls bot top", "missing keyword grid"),
    ("fix mb memb membrane grid 28 45 1 axis 0 0 pressure 1 kspring 1", "missing keyword walls"),
    ("fix mb memb membrane grid 28 45 1 axis 0 0 pressure -1 kspring 1 walls bot top", "pressure -1"),
    ("fix mb memb membrane grid 28 45 1 axis 0 0 pressure 1 kspring 1 walls bot top ends loose", "ends loose"),
    ("fix mb memb membrane grid 28 45 1 axis 0 0 pressure 1 kspring 1 walls bot top colour red", "keyword colour"),
    ("fix mb memb membrane grid 28 45 1 axis 0 0 pressure 1 kspring 1 walls bot nowall\nrun 0", "fix nowall does not exist"),
    ("fix mb memb membrane grid 28 45 1 axis 0 0 pressure 1 kspring 1 walls bot cl\nrun 0", "fix cl is not a fix wall/clump"),
    ("fix mb memb membrane grid 28 45 1 axis 0 0 pressure 1 kspring 1 walls top top\nrun 0", "has no zplane LO wall"),
    ("fix mb memb membrane grid 28 45 1 axis 0 0 pressure v_nope kspring 1 walls bot top\nrun 0", "variable nope does not exist"),
    ("fix mb memb membrane grid 28 45 1 axis 0 0 pressure 1 kspring 1 walls bot top\n"
     "compute tx grains triaxial walls bot top", "missing keyword membrane"),
    ("fix mb memb membrane grid 28 45 1 axis 0 0 pressure 1 kspring 1 walls bot top\n"
     "compute tx grains triaxial membrane bot walls bot top\nthermo_style custom c_tx[1]\nrun 0",
     "fix bot is not a fix membrane"),
    ("fix mb memb membrane grid 28 45 1 axis 0 0 pressure 1 kspring 1 walls bot top\n"
     "compute tx grains triaxial membrane mb walls bot top reference 0 1", "reference V0 0"),
    ("fix w grains wall/clump file khalili2024.demsph grain zplane NULL 0.03 motion servo 1e3 0.5 0.01 "
     "area v_nope\nrun 0", "variable nope does not exist"),
    # an error, not the hang of LAMMPS 4Feb2025's Compute::modify_params on a style keyword
    ("compute tx grains triaxial membrane mb walls bot top\ncompute_modify tx reference",
     "does not support compute_modify reference"),
])
def test_bad_input_names_the_argument(tmp_path, line, msg):
    write_scene(tmp_path / "scene.data")
    with pytest.raises(RuntimeError) as e:
        run_lmp(SCENE + line + "\n", tmp_path)
    assert msg in str(e.value)


def test_walls_must_come_before_the_membrane(tmp_path):
    write_scene(tmp_path / "scene.data")
    text = SCENE.replace("fix bot grains", "fix mb memb membrane grid 28 45 1 axis 0 0 pressure 1 kspring 1 "
                         "walls bot top\nfix bot grains") + "run 0\n"
    with pytest.raises(RuntimeError) as e:
        run_lmp(text, tmp_path)
    assert "must be defined before fix membrane" in str(e.value)
