"""Pore fluid and ghost boundary particles for the consolidated specimen of
in.triaxial_undrained_saturated (called from the input with `shell`):

    python sph_fill.py R H DX LAYERS OUT

R the inner radius of the membrane, H the platen gap (from the consolidated state), DX the
SPH spacing, LAYERS the boundary layers (thickness >= 2h for pair sph/porous wall
extrapolate).  Writes OUT for ``read_data OUT add append`` (fluid type 3, boundary type 4,
masses rho0 times the cell volume; set_sph saturate then sets the fluid masses) with the
rings of demsph.specimen.sph_particles, and prints the counts."""
import pathlib
import sys

try:
    from demsph.specimen import sph_particles, write_sph_particles
except ImportError:    # run from the repository without build/env.sh's PYTHONPATH
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "python"))
    from demsph.specimen import sph_particles, write_sph_particles

R, H, dx = (float(v) for v in sys.argv[1:4])
layers, out = int(sys.argv[4]), sys.argv[5]
fl, vf, bd, vb = sph_particles(R, H, dx, layers=layers)
nf, nb = write_sph_particles(out, fl, vf, bd, vb)
print(f"sph_fill: R {R:.6g} H {H:.6g} dx {dx:.6g} layers {layers}: {nf} fluid, {nb} boundary particles -> {out}")
