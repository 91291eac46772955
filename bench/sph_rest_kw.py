"""Run bench/sph_rest.py bed() with keyword arguments given as JSON and print the free-run KE,
e.g.  python bench/sph_rest_kw.py '{"extra": "pback 1300", "every": 250}'
Defaults: seed 1, porosity 0.45, 600 damped + 2000 free steps, H = Hb = 30 mm (the bed fills
the box).  Needs build/env.sh sourced."""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import sph_rest  # noqa: E402

kw = json.loads(sys.argv[1])
for k, v in dict(seed=1, eps=0.45, n1=600, n2=2000, H=30e-3, Hb=30e-3).items():
    kw.setdefault(k, v)
try:
    r = sph_rest.bed(**kw)
    print(sys.argv[1], "KE", " ".join("%.2e" % k for k in r["ke"]), "| slope", round(r["slope_bed"], 4),
          "total", round(r["total"], 4), "slabs", min(r["slabs"]), max(r["slabs"]), "wall", r["wall_s"])
except RuntimeError as e:
    rows = [l for l in str(e).splitlines() if l.strip()[:1].isdigit()]
    print(sys.argv[1], "FAILED", rows[-12:], [l for l in str(e).splitlines() if "ERROR" in l])
