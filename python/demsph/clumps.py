"""Random, overlap-free packings of two-sphere clumps and LAMMPS data files for them.

A clump is the union of two equal spheres of diameter D whose centres sit at x +/- a e,
with a = (1 - overlap) D / 2 and e a unit axis (overlap ratio 0.8 in Khalili et al. 2024).
In the DEMSPH plugin a clump is one LAMMPS atom (atom_style sphere) whose radius is the
bounding radius D/2 + a; the axis and a live in the per-atom array d2_clump (4 columns).

generate_clumps() places clumps one after the other at uniformly random positions with
axes uniform on the unit sphere (random sequential addition).  A trial position is
accepted if both constituent spheres lie inside the region and no constituent sphere
overlaps a constituent sphere of an already placed clump.  Placed clumps are kept in a
uniform cell grid (cell size = largest bounding diameter), so a trial is tested against
the clumps of the 27 surrounding cells only and the cost is O(N) for a given density.
Bounding spheres are only a quick pre-test: two clumps whose bounding spheres overlap are
accepted if their four sphere pairs are apart.

write_data() writes a LAMMPS data file for atom_style sphere with a "Clumps" section:

    fix cl all property/atom d2_clump 4 ghost yes
    read_data data.clumps fix cl NULL Clumps
    set_clump all density 2650          # mass = density * union volume

Command line:  python -m demsph.clumps --help
"""

import argparse
import math
import sys
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Box", "Cylinder", "ClumpSet", "PlacementError", "clump_volume",
           "grading_counts", "generate_clumps", "write_data", "main"]


class PlacementError(RuntimeError):
    """The generator could not place all requested clumps within max_tries per clump."""

    def __init__(self, message, placed, requested):
        super().__init__(message)
        self.placed = placed
        self.requested = requested


def clump_volume(D, a):
    """Union volume of two spheres of diameter D with centres at +/- a (0 <= a <= D/2).

    V = 2 (4/3) pi R^3 - (pi/12) (4R + l) (2R - l)^2 with R = D/2, l = 2a (the lens
    formula); a = 0 gives one sphere.
    """
    R = 0.5 * np.asarray(D, dtype=float)
    l = 2.0 * np.asarray(a, dtype=float)
    return 2.0 * (4.0 / 3.0) * np.pi * R**3 - (np.pi / 12.0) * (4.0 * R + l) * (2.0 * R - l) ** 2


def union_properties(R, a, rho):
    """Mass and principal inertia (axial, perpendicular through the centre) of the union of
    two spheres of radius R at +/- a along the axis, for density rho.

    Integrates discs of radius r(z)^2 = R^2 - (|z| - a)^2 with 8-point Gauss-Legendre rules
    on [0, a] and [a, a + R]: the integrands are polynomials of degree <= 6 there, so the
    rule is exact.  Independent of the closed forms in src/DEMSPH/demsph_clump.h, which the
    tests compare against it."""
    import numpy as np
    xg, wg = np.polynomial.legendre.leggauss(8)
    m = ia = ip = 0.0
    for lo, hi in ((0.0, a), (a, a + R)):
        if hi <= lo:
            continue
        z = 0.5 * (hi - lo) * xg + 0.5 * (hi + lo)
        w = 0.5 * (hi - lo) * wg
        r2 = R * R - (z - a) ** 2
        m += 2 * rho * np.sum(w * np.pi * r2)
        ia += 2 * rho * np.sum(w * np.pi * r2 ** 2 / 2)
        ip += 2 * rho * np.sum(w * (np.pi * r2 ** 2 / 4 + np.pi * r2 * z * z))
    return float(m), float(ia), float(ip)


# ---------------------------------------------------------------------------- regions
@dataclass(frozen=True)
class Box:
    """Axis-aligned box [xlo,xhi] x [ylo,yhi] x [zlo,zhi]."""
    xlo: float
    xhi: float
    ylo: float
    yhi: float
    zlo: float
    zhi: float

    def __post_init__(self):
        if not (self.xhi > self.xlo and self.yhi > self.ylo and self.zhi > self.zlo):
            raise ValueError(f"Box needs xlo < xhi, ylo < yhi, zlo < zhi, got {self}")

    def bounds(self):
        return (np.array([self.xlo, self.ylo, self.zlo]),
                np.array([self.xhi, self.yhi, self.zhi]))

    def volume(self):
        return (self.xhi - self.xlo) * (self.yhi - self.ylo) * (self.zhi - self.zlo)

    def fits(self, r):
        """True if a sphere of radius r fits into the region."""
        return 2 * r <= min(self.xhi - self.xlo, self.yhi - self.ylo, self.zhi - self.zlo)

    def sample(self, u, r):
        """Point from three uniform numbers u, uniform in the region shrunk by r."""
        return (self.xlo + r + u[0] * (self.xhi - self.xlo - 2 * r),
                self.ylo + r + u[1] * (self.yhi - self.ylo - 2 * r),
                self.zlo + r + u[2] * (self.zhi - self.zlo - 2 * r))

    def inside(self, p, r):
        """True if the sphere of radius r at p lies inside the region."""
        return (self.xlo + r <= p[0] <= self.xhi - r and self.ylo + r <= p[1] <= self.yhi - r
                and self.zlo + r <= p[2] <= self.zhi - r)


@dataclass(frozen=True)
class Cylinder:
    """Vertical (z axis) cylinder of radius `radius` about (cx, cy), zlo <= z <= zhi."""
    cx: float
    cy: float
    radius: float
    zlo: float
    zhi: float

    def __post_init__(self):
        if not (self.radius > 0 and self.zhi > self.zlo):
            raise ValueError(f"Cylinder needs radius > 0 and zlo < zhi, got {self}")

    def bounds(self):
        return (np.array([self.cx - self.radius, self.cy - self.radius, self.zlo]),
                np.array([self.cx + self.radius, self.cy + self.radius, self.zhi]))

    def volume(self):
        return math.pi * self.radius**2 * (self.zhi - self.zlo)

    def fits(self, r):
        return r <= self.radius and 2 * r <= self.zhi - self.zlo

    def sample(self, u, r):
        rho = (self.radius - r) * math.sqrt(u[0])
        phi = 2.0 * math.pi * u[1]
        return (self.cx + rho * math.cos(phi), self.cy + rho * math.sin(phi),
                self.zlo + r + u[2] * (self.zhi - self.zlo - 2 * r))

    def inside(self, p, r):
        dx, dy = p[0] - self.cx, p[1] - self.cy
        rr = self.radius - r
        return rr >= 0 and dx * dx + dy * dy <= rr * rr and self.zlo + r <= p[2] <= self.zhi - r


# ---------------------------------------------------------------------------- result
@dataclass
class ClumpSet:
    """A packing of two-sphere clumps.

    centres (n,3), axes (n,3) unit vectors, D (n,) sphere diameters, a (n,) half centre
    distances; the spheres of clump i are at centres[i] +/- a[i] axes[i].
    """
    centres: np.ndarray
    axes: np.ndarray
    D: np.ndarray
    a: np.ndarray
    region: object = None
    overlap: float = 0.0
    seed: int = 0
    tries: int = 0
    info: dict = field(default_factory=dict)

    def __len__(self):
        return len(self.D)

    @property
    def R(self):
        """Sphere radii D/2."""
        return 0.5 * self.D

    @property
    def bounding_radius(self):
        """Bounding radius D/2 + a (the LAMMPS atom radius)."""
        return 0.5 * self.D + self.a

    @property
    def volume(self):
        """Union volume of each clump."""
        return clump_volume(self.D, self.a)

    def spheres(self):
        """(2n,3) centres and (2n,) radii of all constituent spheres (clump i -> rows 2i, 2i+1)."""
        s = np.empty((2 * len(self), 3))
        s[0::2] = self.centres + self.a[:, None] * self.axes
        s[1::2] = self.centres - self.a[:, None] * self.axes
        return s, np.repeat(self.R, 2)

    def solid_fraction(self):
        """Union volume of the clumps over the region volume."""
        return float(np.sum(self.volume) / self.region.volume()) if self.region else float("nan")

    def write_data(self, path, **kwargs):
        """Write a LAMMPS data file, see write_data()."""
        write_data(path, self, **kwargs)


# ---------------------------------------------------------------------------- grading
def grading_counts(n, grading, overlap):
    """Number of clumps per size for a grading [(D, mass fraction), ...].

    The mass (= volume) fraction f_k of size D_k asks for a number fraction proportional
    to f_k / V_k; the counts are rounded by largest remainder so that they sum to n.
    Returns a list of (D, count) in the order given.
    """
    if not grading:
        raise ValueError("grading is empty")
    Ds = np.array([float(d) for d, _ in grading])
    fs = np.array([float(f) for _, f in grading])
    if np.any(Ds <= 0) or np.any(fs < 0) or fs.sum() <= 0:
        raise ValueError(f"grading needs diameters > 0 and mass fractions >= 0, got {grading}")
    fs = fs / fs.sum()
    w = fs / clump_volume(Ds, 0.5 * (1.0 - overlap) * Ds)
    exact = n * w / w.sum()
    counts = np.floor(exact).astype(int)
    rest = n - counts.sum()
    order = np.argsort(-(exact - counts), kind="stable")
    counts[order[:rest]] += 1
    return [(float(d), int(c)) for d, c in zip(Ds, counts)]


def _diameters(n, rng, diameter, grading, drange, overlap):
    given = sum(x is not None for x in (diameter, grading, drange))
    if given != 1:
        raise ValueError("give exactly one of diameter, grading or drange")
    if diameter is not None:
        if diameter <= 0:
            raise ValueError(f"diameter must be > 0, got {diameter}")
        return np.full(n, float(diameter))
    if grading is not None:
        return np.concatenate([np.full(c, d) for d, c in grading_counts(n, grading, overlap)])
    dmin, dmax = (float(x) for x in drange)
    if not 0 < dmin <= dmax:
        raise ValueError(f"drange needs 0 < Dmin <= Dmax, got {drange}")
    return rng.uniform(dmin, dmax, n)


def _uniforms(rng, batch=512):
    """Endless stream of rows of 5 uniform numbers (3 position, 2 orientation)."""
    while True:
        for row in rng.random((batch, 5)).tolist():
            yield row


# ---------------------------------------------------------------------------- generator
def generate_clumps(n, region, diameter=None, grading=None, drange=None, overlap=0.8,
                    seed=12345, max_tries=10000, gap=0.0, contain="spheres", verbose=False):
    """Place n non-overlapping two-sphere clumps in a Box or Cylinder.

    n          number of clumps
    region     Box(...) or Cylinder(...)
    diameter   sphere diameter D (all clumps equal), or
    grading    [(D, mass fraction), ...] (fractions are normalised), or
    drange     (Dmin, Dmax): D uniform by number in [Dmin, Dmax]
    overlap    overlap ratio, 0 <= overlap < 1: centre distance l = (1 - overlap) D
    seed       seed of numpy's default_rng; the same arguments and seed give the same packing
    max_tries  random trials per clump before giving up (PlacementError)
    gap        minimum clearance between the surfaces of constituent spheres (>= 0)
    contain    "spheres": the constituent spheres lie inside the region (default);
               "bounding": the bounding spheres do (e.g. for fix wall/region on the atoms)

    Clumps are placed from the largest to the smallest.  Returns a ClumpSet; raises
    PlacementError (with .placed and .requested) if a clump finds no free position.
    """
    n = int(n)
    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    if not 0.0 <= overlap < 1.0:
        raise ValueError(f"overlap must be in [0, 1), got {overlap}")
    if gap < 0:
        raise ValueError(f"gap must be >= 0, got {gap}")
    if contain not in ("spheres", "bounding"):
        raise ValueError(f"contain must be 'spheres' or 'bounding', got {contain!r}")
    if max_tries < 1:
        raise ValueError(f"max_tries must be >= 1, got {max_tries}")
    rng = np.random.default_rng(seed)
    D = np.sort(_diameters(n, rng, diameter, grading, drange, overlap))[::-1].copy()
    a = 0.5 * (1.0 - overlap) * D
    R = 0.5 * D
    Rb = R + a
    rwall = Rb if contain == "bounding" else R
    for i in (0, n - 1):
        if not region.fits(rwall[i]):
            raise PlacementError(f"a clump of D = {D[i]:g} does not fit into {region}", 0, n)

    # cell grid over the region's bounding box: two clumps can touch only if their centres
    # are closer than 2 max(Rb) + gap, i.e. in neighbouring cells
    lo, hi = region.bounds()
    h = 2.0 * Rb.max() + gap
    ncell = np.maximum(1, np.floor((hi - lo) / h).astype(int))
    hcell = (hi - lo) / ncell
    nx, ny, nz = (int(c) for c in ncell)
    grid = {}

    cx, cy, cz = [0.0] * n, [0.0] * n, [0.0] * n        # clump centres
    s1 = [None] * n                                      # sphere centres (+a e, -a e)
    s2 = [None] * n
    axes = np.empty((n, 3))
    uni = _uniforms(rng)
    total = 0
    for i in range(n):
        Ri, ai, Rbi, rw = float(R[i]), float(a[i]), float(Rb[i]), float(rwall[i])
        placed = False
        for _ in range(max_tries):
            u = next(uni)
            total += 1
            # clump centre: the midpoint of two points of the convex region shrunk by rw
            p = region.sample(u, rw if contain == "bounding" else Ri)
            z = 2.0 * u[3] - 1.0
            phi = 2.0 * math.pi * u[4]
            rxy = math.sqrt(max(0.0, 1.0 - z * z))
            e = (rxy * math.cos(phi), rxy * math.sin(phi), z)
            q1 = (p[0] + ai * e[0], p[1] + ai * e[1], p[2] + ai * e[2])
            q2 = (p[0] - ai * e[0], p[1] - ai * e[1], p[2] - ai * e[2])
            if contain == "spheres" and not (region.inside(q1, Ri) and region.inside(q2, Ri)):
                continue
            ix = min(nx - 1, max(0, int((p[0] - lo[0]) / hcell[0])))
            iy = min(ny - 1, max(0, int((p[1] - lo[1]) / hcell[1])))
            iz = min(nz - 1, max(0, int((p[2] - lo[2]) / hcell[2])))
            if _collides(grid, ix, iy, iz, nx, ny, nz, p, q1, q2, Ri, Rbi, gap,
                         cx, cy, cz, s1, s2, R, Rb):
                continue
            cx[i], cy[i], cz[i] = p
            s1[i], s2[i] = q1, q2
            axes[i] = e
            grid.setdefault((ix, iy, iz), []).append(i)
            placed = True
            break
        if not placed:
            raise PlacementError(
                f"placed {i} of {n} clumps: clump {i + 1} (D = {D[i]:g}) found no free "
                f"position in {max_tries} tries (solid fraction so far "
                f"{np.sum(clump_volume(D[:i], a[:i])) / region.volume():.3f}); enlarge the "
                f"region, lower n, or raise max_tries", i, n)
        if verbose and (i + 1) % 1000 == 0:
            print(f"  placed {i + 1} of {n} ({total} tries)", file=sys.stderr)

    cs = ClumpSet(centres=np.column_stack([cx, cy, cz]), axes=axes, D=D, a=a, region=region,
                  overlap=float(overlap), seed=seed, tries=total)
    cs.info = {"placed": n, "tries": total, "solid_fraction": cs.solid_fraction()}
    return cs


def _collides(grid, ix, iy, iz, nx, ny, nz, p, q1, q2, Ri, Rbi, gap, cx, cy, cz, s1, s2, R, Rb):
    for jx in range(max(0, ix - 1), min(nx, ix + 2)):
        for jy in range(max(0, iy - 1), min(ny, iy + 2)):
            for jz in range(max(0, iz - 1), min(nz, iz + 2)):
                cell = grid.get((jx, jy, jz))
                if not cell:
                    continue
                for j in cell:
                    dx, dy, dz = p[0] - cx[j], p[1] - cy[j], p[2] - cz[j]
                    cut = Rbi + Rb[j] + gap
                    if dx * dx + dy * dy + dz * dz >= cut * cut:
                        continue          # bounding spheres apart
                    cut = Ri + R[j] + gap
                    cut2 = cut * cut
                    for qa in (q1, q2):
                        for qb in (s1[j], s2[j]):
                            ex, ey, ez = qa[0] - qb[0], qa[1] - qb[1], qa[2] - qb[2]
                            if ex * ex + ey * ey + ez * ez < cut2:
                                return True
    return False


# ---------------------------------------------------------------------------- data file
def write_data(path, clumps, atom_type=1, ntypes=1, density=2650.0, box=None, title=None):
    """Write a LAMMPS data file (atom_style sphere) with a "Clumps" section.

    Atoms lines: id type diameter density x y z, diameter = 2 (D/2 + a) (bounding
    sphere).  The density is a placeholder: read_data gives the mass of the bounding
    sphere; run "set_clump GROUP density RHO" (or "material FILE NAME") after read_data to
    get mass = RHO * union volume.  Clumps lines: id ex ey ez a, read by
    "read_data FILE fix CLFIX NULL Clumps" with "fix CLFIX all property/atom d2_clump 4 ghost yes".
    box: (xlo, xhi, ylo, yhi, zlo, zhi) of the simulation box; default: the region's
    bounding box.
    """
    n = len(clumps)
    if box is None:
        if clumps.region is None:
            raise ValueError("write_data needs box= when the ClumpSet has no region")
        lo, hi = clumps.region.bounds()
        box = (lo[0], hi[0], lo[1], hi[1], lo[2], hi[2])
    if title is None:
        title = (f"{n} two-sphere clumps (overlap {clumps.overlap:g}, seed {clumps.seed}) "
                 f"from demsph.clumps; set_clump GROUP density RHO sets the union masses")
    dia = 2.0 * clumps.bounding_radius
    with open(path, "w") as fp:
        fp.write(f"LAMMPS data file: {title}\n\n")
        fp.write(f"{n} atoms\n{int(ntypes)} atom types\n\n")
        fp.write(f"{box[0]:.12g} {box[1]:.12g} xlo xhi\n")
        fp.write(f"{box[2]:.12g} {box[3]:.12g} ylo yhi\n")
        fp.write(f"{box[4]:.12g} {box[5]:.12g} zlo zhi\n\n")
        fp.write("Atoms # sphere\n\n")
        for i in range(n):
            x = clumps.centres[i]
            fp.write(f"{i + 1} {int(atom_type)} {dia[i]:.12g} {density:.12g} "
                     f"{x[0]:.12g} {x[1]:.12g} {x[2]:.12g}\n")
        fp.write("\nClumps\n\n")
        for i in range(n):
            e = clumps.axes[i]
            fp.write(f"{i + 1} {e[0]:.12g} {e[1]:.12g} {e[2]:.12g} {clumps.a[i]:.12g}\n")


# ---------------------------------------------------------------------------- command line
def _parse_grading(text):
    """'D1:f1,D2:f2,...' -> [(D1, f1), ...]"""
    out = []
    for item in text.split(","):
        try:
            d, f = item.split(":")
            out.append((float(d), float(f)))
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"grading item {item!r} is not D:fraction (e.g. 4.5e-3:0.6,3e-3:0.4)") from None
    return out


def _parser():
    p = argparse.ArgumentParser(
        prog="python -m demsph.clumps",
        description="Place N two-sphere clumps at random (uniform positions, axes uniform on "
                    "the sphere) in a box or a vertical cylinder, with no overlap between "
                    "constituent spheres, and write a LAMMPS data file (atom_style sphere, "
                    "diameter = bounding diameter D + 2a) with a 'Clumps' section "
                    "(id ex ey ez a).  Read it with:  fix cl all property/atom d2_clump 4 "
                    "ghost yes;  read_data FILE fix cl NULL Clumps;  set_clump all density RHO.",
        epilog="Example (units: whatever you use in LAMMPS, here SI):  python -m demsph.clumps "
               "--n 3000 --box 0 0.09 0 0.09 0 0.1 --diameter 4.5e-3 --overlap 0.8 "
               "--seed 1 --out data.clumps")
    p.add_argument("--n", type=int, required=True, help="number of clumps")
    reg = p.add_mutually_exclusive_group(required=True)
    reg.add_argument("--box", type=float, nargs=6,
                     metavar=("XLO", "XHI", "YLO", "YHI", "ZLO", "ZHI"), help="box region")
    reg.add_argument("--cylinder", type=float, nargs=5, metavar=("CX", "CY", "RADIUS", "ZLO", "ZHI"),
                     help="vertical cylinder region (axis along z)")
    size = p.add_mutually_exclusive_group(required=True)
    size.add_argument("--diameter", type=float, metavar="D", help="one sphere diameter for all clumps")
    size.add_argument("--grading", type=_parse_grading, metavar="D1:F1,D2:F2,...",
                      help="sphere diameters with mass fractions (normalised)")
    size.add_argument("--drange", type=float, nargs=2, metavar=("DMIN", "DMAX"),
                      help="sphere diameter uniform (by number) in [DMIN, DMAX]")
    p.add_argument("--overlap", type=float, default=0.8,
                   help="overlap ratio in [0,1): centre distance (1 - overlap) D (default 0.8)")
    p.add_argument("--seed", type=int, default=12345, help="random seed (default 12345)")
    p.add_argument("--max-tries", type=int, default=10000,
                   help="random trials per clump before giving up (default 10000)")
    p.add_argument("--gap", type=float, default=0.0,
                   help="minimum clearance between sphere surfaces (default 0)")
    p.add_argument("--contain", choices=("spheres", "bounding"), default="spheres",
                   help="keep the constituent spheres (default) or the bounding spheres inside "
                        "the region")
    p.add_argument("--type", type=int, default=1, help="atom type of the clumps (default 1)")
    p.add_argument("--ntypes", type=int, default=1, help="number of atom types in the file (default 1)")
    p.add_argument("--density", type=float, default=2650.0,
                   help="density written to the Atoms lines (placeholder for set_clump; default 2650)")
    p.add_argument("--data-box", type=float, nargs=6, metavar=("XLO", "XHI", "YLO", "YHI", "ZLO", "ZHI"),
                   help="simulation box of the data file (default: bounding box of the region)")
    p.add_argument("--out", required=True, help="output data file")
    return p


def main(argv=None):
    args = _parser().parse_args(argv)
    try:
        region = Box(*args.box) if args.box else Cylinder(*args.cylinder)
        cs = generate_clumps(args.n, region, diameter=args.diameter, grading=args.grading,
                             drange=args.drange, overlap=args.overlap, seed=args.seed,
                             max_tries=args.max_tries, gap=args.gap, contain=args.contain,
                             verbose=True)
        if args.type < 1 or args.type > args.ntypes:
            raise ValueError(f"--type {args.type} must be in 1..--ntypes ({args.ntypes})")
        cs.write_data(args.out, atom_type=args.type, ntypes=args.ntypes, density=args.density,
                      box=args.data_box)
    except (PlacementError, ValueError) as exc:
        print(f"demsph.clumps: error: {exc}", file=sys.stderr)
        return 1
    print(f"demsph.clumps: placed {len(cs)} of {args.n} clumps in {region} "
          f"({cs.tries} tries, solid fraction {cs.solid_fraction():.4f}); wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
