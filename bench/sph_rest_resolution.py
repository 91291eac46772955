"""Static error of pair sph/porous over a random bed against resolution and run time
(bench/RESULTS_sph_rest.md, "Error against resolution"): prints one JSON line per case.
    source build/env.sh; python bench/sph_rest_resolution.py
"""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import sph_rest  # noqa: E402

CASES = [(2e-3, 4e-3), (1.5e-3, 3e-3), (1e-3, 2e-3), (4e-3 / 3, 4e-3)]
for dx, h in CASES:
    for seed in (1, 2):
        try:
            r = sph_rest.bed(seed=seed, eps=0.45, n1=600, n2=400, free=False,
                             dx=dx, h=h, gam=1.6e-3 * (dx / 2e-3) ** 3)
            out = dict(dx=dx, h=h, seed=seed, slope_bed=r["slope_bed"], slope_fluid=r["slope_fluid"],
                       slabs_min=min(r["slabs"]), slabs_max=max(r["slabs"]), total=r["total"],
                       wall_s=r["wall_s"], ke_end=r["ke"][-1])
        except RuntimeError as e:
            out = dict(dx=dx, h=h, seed=seed, failed=[l for l in str(e).splitlines() if "ERROR" in l])
        print(json.dumps(out), flush=True)
