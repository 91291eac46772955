"""Pore fluid and ghost boundary particles for the consolidated specimen of
in.triaxial_undrained_saturated (called from the input with `shell`):

    python sph_fill.py R H DX LAYERS OUT [DRAIN [D [N]]]

R the inner radius of the membrane, H the platen gap (from the consolidated state), DX the
SPH spacing, LAYERS the boundary layers (thickness >= 2h for pair sph/porous wall
extrapolate), DRAIN none (default) or bottom (the planes below the bottom platen are
fluid inside R: the buffer of fix sph/open for a drained base, over a porous stone of
spheres of diameter D (default 4.5e-3) and porosity N (default 1 - pi/6; the input passes
the specimen's) as deep as the buffer: demsph.specimen.stone_particles, type 1, density
2650).  Writes OUT for ``read_data OUT add append`` (fluid type 3, boundary type 4,
masses rho0 times the cell volume; set_sph saturate then sets the fluid masses) with the
rings of demsph.specimen.sph_particles, and prints the counts."""
import pathlib
import sys

try:
    from demsph.specimen import sph_particles, stone_particles, write_sph_particles
except ImportError:    # run from the repository without build/env.sh's PYTHONPATH
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "python"))
    from demsph.specimen import sph_particles, stone_particles, write_sph_particles

R, H, dx = (float(v) for v in sys.argv[1:4])
layers, out = int(sys.argv[4]), sys.argv[5]
drain = sys.argv[6] if len(sys.argv) > 6 else "none"
fl, vf, bd, vb = sph_particles(R, H, dx, layers=layers, drain=drain)
solid, ns = None, 0
if drain == "bottom":
    D = float(sys.argv[7]) if len(sys.argv) > 7 else 4.5e-3
    dz = H / max(1, round(H / dx))
    n = float(sys.argv[8]) if len(sys.argv) > 8 else 1 - 3.141592653589793 / 6
    st = stone_particles(R, D, layers * dz, porosity=n)
    solid, ns = (st, D, 2650.0, 1), len(st)
nf, nb = write_sph_particles(out, fl, vf, bd, vb, solid=solid)
print(f"sph_fill: R {R:.6g} H {H:.6g} dx {dx:.6g} layers {layers} drain {drain}: {nf} fluid, {nb} boundary particles, "
      f"{ns} stone spheres -> {out}")
