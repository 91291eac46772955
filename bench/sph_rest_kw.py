"""Run bench/sph_rest.py bed() with keyword arguments given as JSON and print the free-run KE,
e.g.  python bench/sph_rest_kw.py '{"extra": "pback 1300", "H": 0.03, "Hb": 0.03}'
(defaults: seed 1, porosity 0.45, 600 damped + 2000 free steps, H = Hb = 30 mm: bed fills the box)."""
