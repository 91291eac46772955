"""Cylindrical triaxial specimens: random clumps in a cylinder inside a membrane grid.

make_specimen() places n two-sphere clumps at random (demsph.clumps.generate_clumps) in a
cylinder of radius R (the inner face of the membrane) and height H0, at a reduced size
(grown to full size in LAMMPS: radius expansion to the target porosity), and builds the
membrane of fix membrane:
ncol x nrow particles of diameter dm on the cylinder of radius R + dm/2, in rows from the
bottom platen (z = 0) to the top one (z = H0), columns counterclockwise about the axis
(x = y = 0).  The membrane atoms get the IDs n+1 ... n+nrow*ncol in row-major order, the
layout fix membrane ... grid NROW NCOL FIRST expects; rows and columns are about `spacing`
apart.  The platens are two zplane walls of fix wall/clump (z = 0 and z = H0), the
measurements compute triaxial (examples/triaxial_drained).

write_specimen() writes a LAMMPS data file (atom_style sphere, type 1 grains, type 2
membrane) with a Clumps section (membrane particles are single spheres: a = 0) and
returns the grid arguments of fix membrane (nrow, ncol, first) and the top wall position
H0 in a dict.  sph_particles() and write_sph_particles() add the pore fluid (type 3) and
the ghost SPH boundary particles (type 4) that fix membrane/boundary moves with the
membrane and the end walls, for read_data ... add append.

Command line:  python -m demsph.specimen --help
"""

import argparse
import json
import math
import sys

import numpy as np

from .clumps import Cylinder, clump_volume, generate_clumps


def membrane_grid(R, dm, H0, ncol, nrow):
    """Node positions (nrow*ncol, 3), row-major, columns counterclockwise, centre radius R + dm/2."""
    rc = R + 0.5 * dm
    th = 2 * np.pi * np.arange(ncol) / ncol
    z = np.linspace(0.0, H0, nrow)
    pts = np.empty((nrow * ncol, 3))
    for r in range(nrow):
        pts[r * ncol:(r + 1) * ncol, 0] = rc * np.cos(th)
        pts[r * ncol:(r + 1) * ncol, 1] = rc * np.sin(th)
        pts[r * ncol:(r + 1) * ncol, 2] = z[r]
    return pts


def make_specimen(n, R, D=4.5e-3, overlap=0.8, dm=0.87e-3, spacing=1.8e-3, n_target=0.48,
                  scale=0.7, seed=2024):
    """Clumps and membrane of a specimen; returns (ClumpSet, membrane nodes, info dict).

    The height H0 is the one at which n clumps of full size D have the porosity n_target in
    the cylinder of radius R.  The clumps are placed at the reduced size scale * D (random
    sequential addition needs room) and grown to D in LAMMPS (radius expansion, set_clump
    diameter), so the packing reaches n_target before consolidation."""
    if not 0.3 <= scale <= 1.0:
        raise ValueError(f"scale must be in [0.3, 1], got {scale}")
    vfull = float(clump_volume(D, 0.5 * (1 - overlap) * D)) * n
    H0 = vfull / (1 - n_target) / (np.pi * R * R)
    if H0 <= 2 * D:
        raise ValueError(f"specimen height {H0} too small for clumps of {D}: more clumps")
    clumps = generate_clumps(n, Cylinder(0.0, 0.0, R, 0.0, H0), diameter=scale * D, overlap=overlap,
                             seed=seed)
    ncol = max(8, int(round(2 * np.pi * (R + 0.5 * dm) / spacing)))
    nrow = max(3, int(round(H0 / spacing)) + 1)
    if H0 / (nrow - 1) - dm >= scale * D or 2 * np.pi * (R + 0.5 * dm) / ncol - dm >= scale * D:
        raise ValueError("membrane gaps let grains through: lower the spacing")
    nodes = membrane_grid(R, dm, H0, ncol, nrow)
    info = dict(nclumps=n, nrow=nrow, ncol=ncol, first=n + 1, R=R, H0=H0, dm=dm, D=D,
                D_initial=scale * D, overlap=overlap, porosity_target=n_target,
                porosity_initial=1 - scale**3 * (1 - n_target), seed=seed)
    return clumps, nodes, info


def write_specimen(path, clumps, nodes, info, margin=1.5):
    """LAMMPS data file: grains (type 1), membrane (type 2), Clumps section."""
    n = len(clumps)
    m = len(nodes)
    Rb = margin * (info["R"] + info["dm"])
    zlo, zhi = -0.1 * info["H0"] - info["D"], 1.1 * info["H0"] + info["D"]
    dia = 2.0 * clumps.bounding_radius
    with open(path, "w") as fp:
        fp.write(f"LAMMPS data file: triaxial specimen from demsph.specimen {json.dumps(info)}\n\n")
        fp.write(f"{n + m} atoms\n2 atom types\n\n")
        fp.write(f"{-Rb:.12g} {Rb:.12g} xlo xhi\n{-Rb:.12g} {Rb:.12g} ylo yhi\n{zlo:.12g} {zhi:.12g} zlo zhi\n\n")
        fp.write("Atoms # sphere\n\n")
        for i in range(n):
            x = clumps.centres[i]
            fp.write(f"{i + 1} 1 {dia[i]:.12g} 2650 {x[0]:.12g} {x[1]:.12g} {x[2]:.12g}\n")
        for k in range(m):
            x = nodes[k]
            fp.write(f"{n + k + 1} 2 {info['dm']:.12g} 1100 {x[0]:.12g} {x[1]:.12g} {x[2]:.12g}\n")
        fp.write("\nClumps\n\n")
        for i in range(n):
            e = clumps.axes[i]
            fp.write(f"{i + 1} {e[0]:.12g} {e[1]:.12g} {e[2]:.12g} {clumps.a[i]:.12g}\n")
        for k in range(m):
            fp.write(f"{n + k + 1} 0 0 1 0\n")
    return info


def sph_particles(R, H0, dx, layers=3, zbot=0.0, drain="none"):
    """Pore-fluid and ghost boundary particles of an SPH specimen (fix membrane/boundary).

    Particles on concentric rings about the axis: ring j at radius (j + 1/2) dr with
    round(2 pi r / dx) points (dr = R / round(R / dx)), in planes (i + 1/2) dz apart
    (dz = H0 / round(H0 / dx)).  The fluid fills the cylinder of radius R (the inner face of
    the membrane) between the platens z = zbot and zbot + H0; the boundary particles are
    `layers` more rings outside it (radii R + (k + 1/2) dr, between the platens) and
    `layers` planes beyond each platen over the disc of radius R + layers dr (closing the
    corners), so every fluid particle is dr or dz from its nearest wall particle.  Each
    particle carries the volume of its cell, 2 pi r dr dz / n (its mass is rho0 times that:
    the fluid starts at the density rho0 everywhere).  With pair sph/porous ``wall
    extrapolate``, layers of total thickness 2h suffice.
    Returns (fluid (nf, 3), fluid cell volumes (nf,), boundary (nb, 3), boundary volumes (nb,))."""
    if dx <= 0 or layers < 1 or R <= 0 or H0 <= 0:
        raise ValueError(f"need R, H0, dx > 0 and layers >= 1, got {R}, {H0}, {dx}, {layers}")
    if drain not in ("none", "bottom"):
        raise ValueError(f"drain must be 'none' or 'bottom', got {drain!r}")
    nr = max(1, int(round(R / dx)))
    dr = R / nr
    nz = max(1, int(round(H0 / dx)))
    dz = H0 / nz

    def rings(j0, j1):
        pts, vol = [], []
        for j in range(j0, j1):
            r = (j + 0.5) * dr
            n = max(3, int(round(2 * np.pi * r / dx)))
            th = 2 * np.pi * (np.arange(n) + 0.5 * (j % 2)) / n
            pts.append(np.column_stack([r * np.cos(th), r * np.sin(th)]))
            vol.append(np.full(n, 2 * np.pi * r * dr * dz / n))
        return np.vstack(pts), np.concatenate(vol)

    inner, vin = rings(0, nr)
    outer, vout = rings(nr, nr + layers)
    disc, vdisc = rings(0, nr + layers)
    zs = zbot + (np.arange(nz) + 0.5) * dz
    fl = np.vstack([np.column_stack([inner, np.full(len(inner), z)]) for z in zs])
    vf = np.tile(vin, nz)
    bd = [np.column_stack([outer, np.full(len(outer), z)]) for z in zs]
    vb = [np.tile(vout, nz)]
    fl, vf = [fl], [vf]
    for k in range(layers):
        for z in (zbot - (k + 0.5) * dz, zbot + H0 + (k + 0.5) * dz):
            if drain == "bottom" and z < zbot:
                fl.append(np.column_stack([inner, np.full(len(inner), z)]))
                vf.append(vin)
                bd.append(np.column_stack([outer, np.full(len(outer), z)]))
                vb.append(vout)
            else:
                bd.append(np.column_stack([disc, np.full(len(disc), z)]))
                vb.append(vdisc)
    return np.vstack(fl), np.concatenate(vf), np.vstack(bd), np.concatenate(vb)


def stone_particles(R, D, depth, zbot=0.0, porosity=1 - np.pi / 6):
    """A porous stone below the bottom platen of a drained specimen: spheres of diameter D
    on a simple-cubic lattice of spacing a = D ((pi/6)/(1 - porosity))^(1/3) (the spheres'
    volumes sum to 1 - porosity of the lattice's volume; below 1 - pi/6 = 0.476 neighbours
    overlap, which pair sph/porous, summing each sphere's volume, does not mind) inside radius R,
    from z = zbot down to at least `depth` below it (centres at zbot - (k + 1/2) a).  In
    in.triaxial_undrained_saturated (drain bottom) they are fixed solids that only enter the
    porosity of pair sph/porous, so that the fluid next to the open plane (fix sph/open) sees
    a porous medium on both sides of it (without it the porosity jumps at the plane and the
    fluid there is compressed: the buffer drained outward while the specimen dilated).
    Returns the centres (n, 3)."""
    if R <= 0 or D <= 0 or depth <= 0 or not 0 < porosity < 1:
        raise ValueError(f"need R, D, depth > 0 and 0 < porosity < 1, got {R}, {D}, {depth}, {porosity}")
    a = D * (np.pi / 6 / (1 - porosity)) ** (1 / 3)
    m = int(np.ceil(R / a))
    g = (np.arange(-m, m) + 0.5) * a
    gx, gy = np.meshgrid(g, g)
    keep = np.hypot(gx, gy) < R
    disc = np.column_stack([gx[keep], gy[keep]])
    nk = int(np.ceil(depth / a))
    return np.vstack([np.column_stack([disc, np.full(len(disc), zbot - (k + 0.5) * a)])
                      for k in range(nk)])


def write_sph_particles(path, fluid, vfluid, boundary, vboundary, rho0=1000.0, types=(3, 4),
                        diameter=1e-4, solid=None):
    """A data file of the fluid and boundary particles of sph_particles(), for
    ``read_data FILE add append`` (atom_style sphere; the mass of a particle is rho0 times
    its cell volume, written as the density of a sphere of the given diameter).  solid =
    (centres, diameter, density, type) appends solid spheres (stone_particles) after them."""
    pts = np.vstack([fluid, boundary])
    mass = rho0 * np.concatenate([vfluid, vboundary])
    dens = mass / (np.pi / 6 * diameter**3)
    diam = np.full(len(pts), diameter)
    typ = np.concatenate([np.full(len(fluid), types[0]), np.full(len(boundary), types[1])])
    if solid is not None and len(solid[0]):
        pts = np.vstack([pts, solid[0]])
        dens = np.concatenate([dens, np.full(len(solid[0]), solid[2])])
        diam = np.concatenate([diam, np.full(len(solid[0]), solid[1])])
        typ = np.concatenate([typ, np.full(len(solid[0]), solid[3])])
    lo, hi = pts.min(axis=0) - diam.max(), pts.max(axis=0) + diam.max()
    with open(path, "w") as fp:
        fp.write(f"LAMMPS data file: SPH fluid ({len(fluid)}) and boundary ({len(boundary)}) particles "
                 f"from demsph.specimen\n\n{len(pts)} atoms\n{int(typ.max())} atom types\n\n")
        for a, l, h in zip("xyz", lo, hi):
            fp.write(f"{l:.12g} {h:.12g} {a}lo {a}hi\n")
        fp.write("\nAtoms # sphere\n\n")
        for k, x in enumerate(pts):
            fp.write(f"{k + 1} {int(typ[k])} {diam[k]:.12g} {dens[k]:.12g} {x[0]:.12g} {x[1]:.12g} {x[2]:.12g}\n")
    return len(fluid), len(boundary)


def _parser():
    p = argparse.ArgumentParser(
        prog="python -m demsph.specimen", description=__doc__.split("\n\n")[0],
        epilog="The data file is for fix membrane (grid NROW NCOL FIRST, printed), two zplane walls "
               "of fix wall/clump (the platens at z = 0 and z = H0) and compute triaxial; with --sph, "
               "the boundary particles (type 4) are moved by fix membrane/boundary.  Prints the "
               "specimen as JSON, the commands, and last the -var arguments of "
               "examples/triaxial_drained/in.triaxial_drained.")
    p.add_argument("--n", type=int, default=200, help="number of clumps (200)")
    p.add_argument("--radius", type=float, default=12.5e-3, help="inner radius of the membrane (m)")
    p.add_argument("--diameter", type=float, default=4.5e-3, help="clump sphere diameter (m)")
    p.add_argument("--overlap", type=float, default=0.8)
    p.add_argument("--dm", type=float, default=0.87e-3, help="membrane particle diameter (m)")
    p.add_argument("--spacing", type=float, default=1.8e-3, help="membrane grid spacing (m)")
    p.add_argument("--porosity", type=float, default=0.48, help="porosity at full size (0.48)")
    p.add_argument("--scale", type=float, default=0.7, help="initial size / full size (0.7)")
    p.add_argument("--seed", type=int, default=2024)
    p.add_argument("--out", default="data.specimen")
    p.add_argument("--sph", type=float, default=None, metavar="DX",
                   help="also write SPH fluid and boundary particles of spacing DX (m) to --sph-out")
    p.add_argument("--layers", type=int, default=3, help="boundary layers (3)")
    p.add_argument("--sph-out", default="sph.data", help="data file for read_data ... add append")
    return p


def main(argv=None):
    a = _parser().parse_args(argv)
    clumps, nodes, info = make_specimen(a.n, a.radius, a.diameter, a.overlap, a.dm, a.spacing,
                                        a.porosity, a.scale, a.seed)
    write_specimen(a.out, clumps, nodes, info)
    if a.sph:
        fl, vf, bd, vb = sph_particles(a.radius, info["H0"], a.sph, layers=a.layers)
        nf, nb = write_sph_particles(a.sph_out, fl, vf, bd, vb)
        info.update(sph_out=a.sph_out, nfluid=nf, nboundary=nb)
    print(json.dumps(info))
    print(f"# fix bot grains wall/clump ... zplane 0 NULL friction no\n"
          f"# fix top grains wall/clump ... zplane NULL {info['H0']:.9g} friction no ...\n"
          f"# fix mb memb membrane grid {info['nrow']} {info['ncol']} {info['first']} axis 0 0 "
          f"pressure P kspring K walls bot top\n"
          f"# compute tx grains triaxial membrane mb walls bot top")
    if a.sph:
        print(f"# read_data {a.sph_out} add append   (fluid type 3, boundary type 4; group bnd type 4)\n"
              f"# fix mbnd bnd membrane/boundary membrane mb walls bot top")
    print("# the -var arguments of examples/triaxial_drained/in.triaxial_drained:")
    print(f"lmp -var data {a.out} -var nrow {info['nrow']} -var ncol {info['ncol']} "
          f"-var first {info['first']} -var H0 {info['H0']:.9g} -var D {info['D']:.9g} "
          f"-var D0 {info['D_initial']:.9g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
