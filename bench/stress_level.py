"""Drained against undrained stress ratios at the same stress level (issue 13: "the undrained
effective stress path at large strain reaches the same stress ratio q/p' as the drained
test of the same specimen").

From one consolidated restart of examples/triaxial_undrained/in.triaxial_undrained_saturated
(-var stop12 yes; for Table 3 the one that bench/table3_cost.sh writes, table3_cons.restart),
the dry shearing of tests/test_undrained_saturated.py's inline input DRY: undrained (fix
servo/undrained, membrane at 50 kPa - u) and drained with the membrane at each SIGMA3, to
EAMAX at V m/s on 2 ranks; prints q/p' and p' in 2 % bins of eps_a.

    source build/env.sh
    bash bench/table3_cost.sh /tmp/t3cost 1 20000        # writes /tmp/t3cost/table3_cons.restart
    python bench/stress_level.py --restart /tmp/t3cost/table3_cons.restart --table3 \
        --sigma3 250e3 50e3 --eamax 0.10 --v 0.1

Measured 25 Dec 2026 (Table 3, to 10 % at 0.1 m/s): examples/triaxial_undrained/README.md,
"Drained against undrained".
"""
import argparse
import pathlib
import shutil
import sys
import tempfile

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))
import test_undrained_saturated as T  # noqa: E402
from conftest import run_lmp  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--restart", required=True)
    ap.add_argument("--table3", action="store_true", help="the Table-3 specimen (else the quick one)")
    ap.add_argument("--sigma3", nargs="+", default=["250e3", "50e3"])
    ap.add_argument("--eamax", type=float, default=0.10)
    ap.add_argument("--v", type=float, default=0.1)
    ap.add_argument("--workdir", default=None)
    a = ap.parse_args()
    if a.table3:
        geo = dict(H0="0.12754584", nrow=72, ncol=89, first=2107)
        H = 0.1265
    else:
        from demsph.specimen import make_specimen
        _, _, info = make_specimen(200, 12.5e-3)
        geo = dict(H0=f"{info['H0']:.12g}", nrow=info["nrow"], ncol=info["ncol"], first=info["first"])
        H = 0.04742
    n = int(np.ceil(a.eamax * H / (a.v * T.DT)))
    scenes = {"undrained": T.DRY.format(
        servo="fix und all servo/undrained triaxial tx sigma3 50e3 kskel 1e7\n"
              "variable p3 equal 50e3-f_und", pressure="v_p3", q="f_und[6]", pp="f_und[7]",
        n=n, v=a.v, **geo)}
    for s3 in a.sigma3:
        scenes["drained " + s3] = T.DRY.format(servo="", pressure=s3, q=f"c_tx[5]-{s3}",
                                               pp=f"(c_tx[5]+2*{s3})/3", n=n, v=a.v, **geo)
    base = pathlib.Path(a.workdir or tempfile.mkdtemp())
    for k, text in scenes.items():
        wd = base / k.replace(" ", "_")
        wd.mkdir(parents=True, exist_ok=True)
        shutil.copy(a.restart, wd / "cons.restart")
        run_lmp(text, wd, 2, timeout=3600)
        p = np.loadtxt(wd / "path.txt")
        eta, pe = [], []
        for lo in np.arange(0.0, a.eamax - 1e-9, 0.02):
            m = (p[:, 0] >= lo) & (p[:, 0] < lo + 0.02)
            eta.append(f"{np.mean(p[m, 1] / p[m, 2]):.3f}")
            pe.append(f"{p[m, 2].mean() / 1e3:.0f}")
        print(f"{k}: q/p' {' / '.join(eta)}; p' (kPa) {' / '.join(pe)}", flush=True)


if __name__ == "__main__":
    main()
