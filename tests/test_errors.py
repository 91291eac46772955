"""Bad input gives a clear LAMMPS error naming the problem, never a crash or hang."""
import pytest

from conftest import POTENTIALS, new_lammps

GOOD_PAIR = "pair_style granular/clump\npair_coeff * * kn 5e6 kt 5e6 mu 0.5\n"


def base(atom_style="sphere", prop=True, ntypes=1):
    s = f"""
units si
atom_style {atom_style}
atom_modify map array
comm_modify vel yes
boundary f f f
"""
    if prop:
        s += "fix cl all property/atom d2_clump 4 ghost yes\n"
    s += f"""region box block -0.02 0.02 -0.02 0.02 -0.02 0.02
create_box {ntypes} box
create_atoms 1 single 0 0 0
create_atoms 1 single 0.0053 0 0
"""
    return s


CLUMPS = "set_clump all diameter 4.5e-3 overlap 0.8 axis 1 0 0 density 2650\n"

CASES = {
    "unknown pair keyword": (base() + CLUMPS + "pair_style granular/clump foo 1\n",
                             "Unknown pair_style granular/clump keyword foo"),
    "dtsafety out of range": (base() + CLUMPS + "pair_style granular/clump dtsafety 0\n",
                              "dtsafety value 0"),
    "dtcheck bad value": (base() + CLUMPS + "pair_style granular/clump dtcheck maybe\n",
                          "dtcheck value maybe"),
    "missing kn": (base() + CLUMPS + "pair_style granular/clump\npair_coeff * * kt 5e6 mu 0.5\n",
                   "missing kn"),
    "negative kn": (base() + CLUMPS + "pair_style granular/clump\npair_coeff * * kn -5e6 kt 5e6 mu 0.5\n",
                    "value -5e6 for kn: must be > 0"),
    "negative kt": (base() + CLUMPS + "pair_style granular/clump\npair_coeff * * kn 5e6 kt -1 mu 0.5\n",
                    "value -1 for kt"),
    "negative mu": (base() + CLUMPS + "pair_style granular/clump\npair_coeff * * kn 5e6 kt 5e6 mu -0.1\n",
                    "value -0.1 for mu"),
    "damping ratio >= 1": (base() + CLUMPS + "pair_style granular/clump\npair_coeff * * kn 5e6 kt 5e6 mu 0.5 dampn 1.0\n",
                           "value 1.0 for dampn"),
    "keyword without value": (base() + CLUMPS + "pair_style granular/clump\npair_coeff * * kn 5e6 kt 5e6 mu\n",
                              "keyword mu needs a value"),
    "not a number": (base() + CLUMPS + "pair_style granular/clump\npair_coeff * * kn five kt 5e6 mu 0.5\n",
                     "five"),
    "unknown pair_coeff keyword": (base() + CLUMPS + "pair_style granular/clump\npair_coeff * * kn 5e6 kt 5e6 mu 0.5 kr 3\n",
                                   "Unknown pair_coeff granular/clump keyword kr"),
    "missing material file": (base() + CLUMPS + "pair_style granular/clump\npair_coeff * * file nosuch.demsph grain\n",
                              "nosuch.demsph"),
    "unknown material": (base() + CLUMPS + f"pair_style granular/clump\npair_coeff * * file {POTENTIALS}/khalili2024.demsph sand\n",
                         "Material sand not found"),
    "wrong number of materials": (base(ntypes=2) + CLUMPS + f"pair_style granular/clump\npair_coeff * * file {POTENTIALS}/khalili2024.demsph grain\n",
                                  "one material name per atom type (2), got 1"),
    "type pair not set": (base(ntypes=2) + CLUMPS + "pair_style granular/clump\npair_coeff 1 1 kn 5e6 kt 5e6 mu 0.5\nrun 0\n",
                          "coeffs are not set"),
    "overlap >= 1": (base() + "set_clump all diameter 4.5e-3 overlap 1.0 axis 1 0 0 density 2650\n",
                     "set_clump overlap 1.0: must be in [0,1)"),
    "overlap < 0": (base() + "set_clump all diameter 4.5e-3 overlap -0.2 axis 1 0 0 density 2650\n",
                    "set_clump overlap -0.2"),
    "negative diameter": (base() + "set_clump all diameter -4.5e-3 single\n", "set_clump diameter -4.5e-3"),
    "diameter without shape": (base() + "set_clump all diameter 4.5e-3 density 2650\n",
                               "diameter needs overlap OV (two spheres) or single"),
    "zero axis": (base() + "set_clump all diameter 4.5e-3 overlap 0.8 axis 0 0 0\n", "axis 0 0 0"),
    "clump without axis": (base() + "set_clump all diameter 4.5e-3 overlap 0.8 density 2650\n",
                           "has no unit axis"),
    "set_clump without property": (base(prop=False) + CLUMPS, "requires the per-atom array d2_clump"),
    "set_clump needs sphere atoms": (base(atom_style="atomic", prop=True) + CLUMPS,
                                     "requires atom attributes radius and rmass"),
    "set_clump bad group": (base() + "set_clump nogroup density 2650\n", "set_clump group ID nogroup"),
    "set_clump negative density": (base() + "set_clump all density -1\n", "set_clump density -1"),
    "wrong atom style": (base(atom_style="atomic") + "mass 1 1.0\n" + GOOD_PAIR + "run 0\n",
                         "requires atom attributes radius, rmass, omega, torque"),
    "no ghost velocity": (base() + CLUMPS + "comm_modify vel no\n" + GOOD_PAIR + "run 0\n",
                          "comm_modify vel yes"),
    "property without ghost": (base(prop=False).replace("region box", "fix cl all property/atom d2_clump 4\nregion box")
                               + CLUMPS + GOOD_PAIR + "run 0\n", "d2_clump needs ghost yes"),
    "property with wrong width": (base(prop=False).replace("region box", "fix cl all property/atom d2_clump 3 ghost yes\nregion box")
                                  + GOOD_PAIR + "run 0\n", "d2_clump must be an array of 4 columns"),
    "clump data without axis": (base() + CLUMPS + "set atom 1 d2_clump[1] 0.0\n" + GOOD_PAIR + "run 0\n",
                                "has no unit axis"),
    "half-length beyond radius": (base() + CLUMPS + "set atom 1 d2_clump[4] 0.01\n" + GOOD_PAIR + "run 0\n",
                                  "half-length d2_clump[4] outside [0, radius)"),
    "fix nve/clump without property": (base(prop=False) + "fix 1 all nve/clump\n" + GOOD_PAIR + "run 0\n",
                                       "no clump geometry array d2_clump"),
    "fix nve/clump bad damp": (base() + CLUMPS + "fix 1 all nve/clump damp 1.5\n", "damp value 1.5"),
    "fix nve/clump unknown keyword": (base() + CLUMPS + "fix 1 all nve/clump dump 0.5\n",
                                      "Unknown fix nve/clump keyword dump"),
    "2d simulation": (base().replace("boundary f f f", "dimension 2\nboundary f f p").replace("-0.02 0.02\ncreate_box", "-0.001 0.001\ncreate_box")
                      + CLUMPS + GOOD_PAIR + "run 0\n", "requires a 3d simulation"),
    "fix nve/clump on atomic": (base(atom_style="atomic") + "fix 1 all nve/clump\n",
                                "requires atom attributes radius, rmass, omega, torque"),
    "time step too large (error mode)": (base() + CLUMPS + "pair_style granular/clump dtcheck error\n"
                                         "pair_coeff * * kn 5e6 kt 5e6 mu 0.5\nfix 1 all nve/clump\ntimestep 1e-5\nrun 0\n",
                                         "exceeds the stable limit"),
}


@pytest.mark.parametrize("name", list(CASES))
def test_bad_input_gives_clear_error(name):
    text, expected = CASES[name]
    L = new_lammps()
    try:
        with pytest.raises(Exception) as err:
            L.commands_string(text)
        assert expected in str(err.value), f"{name}: got {err.value}"
        assert "ERROR" in str(err.value)
    finally:
        L.close()


def test_time_step_error_by_default_warning_on_request(tmp_path):
    """The guard stops by default and warns with dtcheck warn: dt above
    0.5 * 2 / sqrt(2 k_max w_max), with w = (1 + max(r_b^2 / (Ip/m), R^2 / (Ia/m))) / m the
    contact-point mobility of the clump.  Table 3 clump: m = 1.63865e-4 kg, r_b = 2.7 mm,
    Ip/m = 2.6055e-6 m2 -> w = 3.798/m, k = 5e6 N/m: dt_crit = 4.1543e-6 s, limit 2.07716e-6 s."""
    L = new_lammps()
    try:
        with pytest.raises(Exception, match="Time step 2.1e-06 exceeds the stable limit 2.07716e-06"):
            L.commands_string(base() + CLUMPS + GOOD_PAIR + "fix 1 all nve/clump\ntimestep 2.1e-6\nrun 0\n")
    finally:
        L.close()
    log = tmp_path / "log.lammps"
    L = new_lammps(str(log))
    try:
        L.commands_string(base() + CLUMPS + GOOD_PAIR.replace("clump\n", "clump dtcheck warn\n") +
                          "fix 1 all nve/clump\ntimestep 2.1e-6\nrun 0\n")
        L.command("timestep 2.0e-6")
        L.command("run 0")
    finally:
        L.close()
    text = log.read_text()
    assert text.count("exceeds the stable limit") == 1
    assert "running unprotected" in text
    assert ": 2.07716e-06 (binding)" in text
