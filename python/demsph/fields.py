"""SPH particle snapshots: readers, kernel interpolation, pressure-field phases.

Readers (one list of :class:`Snapshot` per file, in file order):

* :func:`read_dump_text` -- LAMMPS ``dump custom`` text files (``ITEM: TIMESTEP`` ...
  ``ITEM: ATOMS id type x y z ...``), several snapshots per file;
* :func:`read_h5` -- the ``dump h5`` files of DEMSPH (root attribute ``format =
  "demsph-h5 1"``; one group ``/snapshots/<step, 12 digits>`` per snapshot with the
  attributes step, time, natoms, boxlo, boxhi and one 1-D dataset per dump keyword);
* :func:`read_snapshots` picks one of the two from the file's first bytes.

Every snapshot's columns are numpy arrays named exactly as the dump keywords (``id``,
``type``, ``x``, ``f_und``, ``d_demsph_pf``, ``c_name[2]`` ...), rows sorted by id.

Interpolation (:func:`interpolate`): the SPH kernel of the solver, Wendland C2 in 3-D with
support radius 2h (``src/DEMSPH/demsph_kernel.h``, re-implemented here in numpy), and

* ``order=0``: Shepard, p(x) = sum_j V_j p_j W_j / sum_j V_j W_j, exact for constant fields;
* ``order=1`` (default): the first-order moving-least-squares correction of the same
  weights: p(x) = a where (a, b) minimise sum_j V_j W_j (p_j - a - b.(x_j - x))^2.  It
  reproduces every linear field exactly (to round-off) on disordered particles wherever
  the neighbourhood spans 3-D (the 4x4 moment matrix is well conditioned); the error on a
  smooth field is O(h^2): |p - p_exact| <= C h^2 max|D^2 p| with the constant C measured in
  ``tests/test_plots.py`` (doc/howto_triaxial_workflow.rst gives it).  Where the moment
  matrix is ill conditioned (fewer than 6 neighbours, or condition number above
  ``cond_max``, e.g. at the edge of the particle cloud) the Shepard value is returned;
  where no particle is within 2h, NaN.

V_j = m_j / rho_j when masses and densities are given, else equal volumes (the constant
cancels).  The neighbour search is a cell list of side 2h in numpy (no scipy).

Phases of the pore-pressure field (:func:`field_statistics`, :func:`detect_phases`):
see the docstring of :func:`detect_phases` and doc/howto_triaxial_workflow.rst.
"""

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Snapshot", "read_dump_text", "read_h5", "read_snapshots", "wendland_c2",
           "interpolate", "plane_grid", "mls_gradient", "field_statistics", "detect_phases"]

H5_FORMAT = "demsph-h5 1"


@dataclass
class Snapshot:
    step: int
    natoms: int
    boxlo: np.ndarray
    boxhi: np.ndarray
    columns: dict = field(default_factory=dict)
    time: float = float("nan")

    def __getitem__(self, key):
        try:
            return self.columns[key]
        except KeyError:
            raise KeyError(f"column {key!r} not in the snapshot of step {self.step} "
                           f"(columns: {' '.join(self.columns)})") from None

    def __contains__(self, key):
        return key in self.columns

    @property
    def positions(self):
        return np.column_stack([self["x"], self["y"], self["z"]])

    def select(self, mask):
        """A snapshot with the rows where mask is true."""
        cols = {k: v[mask] for k, v in self.columns.items()}
        return Snapshot(self.step, int(np.count_nonzero(mask)), self.boxlo, self.boxhi, cols,
                        self.time)


def _sorted_by_id(cols):
    if "id" in cols:
        order = np.argsort(cols["id"], kind="stable")
        cols = {k: v[order] for k, v in cols.items()}
    return cols


_INT_COLUMNS = ("id", "type", "mol", "proc", "procp1")


def read_dump_text(path):
    """Snapshots of a LAMMPS dump custom (or atom) text file."""
    snaps = []
    with open(path) as f:
        lines = f.read().splitlines()
    i, n = 0, len(lines)
    while i < n:
        if not lines[i].startswith("ITEM: TIMESTEP"):
            if lines[i].strip():
                raise ValueError(f"{path}:{i + 1}: expected 'ITEM: TIMESTEP', got {lines[i]!r}")
            i += 1
            continue
        step = int(lines[i + 1].split()[0])
        i += 2
        time = float("nan")
        natoms = None
        lo, hi = np.zeros(3), np.zeros(3)
        while i < n and not lines[i].startswith("ITEM: ATOMS"):
            item = lines[i]
            if item.startswith("ITEM: TIME"):
                time = float(lines[i + 1])
                i += 2
            elif item.startswith("ITEM: NUMBER OF ATOMS"):
                natoms = int(lines[i + 1])
                i += 2
            elif item.startswith("ITEM: BOX BOUNDS"):
                for d in range(3):
                    v = lines[i + 1 + d].split()
                    lo[d], hi[d] = float(v[0]), float(v[1])
                i += 4
            elif item.startswith("ITEM:"):
                i += 2              # ITEM: UNITS and others: one value line
            else:
                raise ValueError(f"{path}:{i + 1}: unexpected line {item!r}")
        if natoms is None or i >= n:
            raise ValueError(f"{path}: truncated snapshot at step {step}")
        names = lines[i].split()[2:]
        rows = lines[i + 1:i + 1 + natoms]
        if len(rows) < natoms:
            raise ValueError(f"{path}: step {step}: {len(rows)} of {natoms} atom lines")
        i += 1 + natoms
        data = np.loadtxt(rows, ndmin=2) if natoms else np.zeros((0, len(names)))
        if data.shape[1] != len(names):
            raise ValueError(f"{path}: step {step}: {data.shape[1]} values per line for "
                             f"{len(names)} columns")
        cols = {}
        for k, name in enumerate(names):
            col = data[:, k]
            cols[name] = col.astype(np.int64) if name in _INT_COLUMNS else col
        snaps.append(Snapshot(step, natoms, lo.copy(), hi.copy(), _sorted_by_id(cols), time))
    return snaps


def read_h5(path):
    """Snapshots of a DEMSPH dump h5 file (layout in the module docstring)."""
    import h5py
    snaps = []
    with h5py.File(path, "r") as f:
        fmt = f.attrs.get("format")
        if isinstance(fmt, bytes):
            fmt = fmt.decode()
        if fmt != H5_FORMAT:
            raise ValueError(f"{path}: root attribute format is {fmt!r}, expected {H5_FORMAT!r}")
        grp = f["snapshots"]
        for key in sorted(grp.keys()):
            g = grp[key]
            cols = {name: np.asarray(g[name][()]) for name in g.keys()}
            a = g.attrs
            snaps.append(Snapshot(int(a["step"]), int(a["natoms"]),
                                  np.asarray(a["boxlo"], float), np.asarray(a["boxhi"], float),
                                  _sorted_by_id(cols), float(a.get("time", float("nan")))))
    snaps.sort(key=lambda s: s.step)
    return snaps


def read_snapshots(path):
    """Snapshots of a dump file: HDF5 (by its signature) or dump custom text."""
    with open(path, "rb") as f:
        magic = f.read(8)
    if magic == b"\x89HDF\r\n\x1a\n":
        return read_h5(path)
    return read_dump_text(path)


# ------------------------------------------------------------------------------ kernel

def wendland_c2(r, h, dim=3):
    """Wendland C2 kernel of demsph_kernel.h: alpha (1 - q/2)^4 (2q + 1), q = r/h < 2."""
    if dim == 3:
        alpha = 21.0 / (16.0 * math.pi * h ** 3)
    elif dim == 2:
        alpha = 7.0 / (4.0 * math.pi * h ** 2)
    else:
        raise ValueError("dim must be 2 or 3")
    q = np.asarray(r, float) / h
    t = np.clip(1.0 - 0.5 * q, 0.0, None)
    t2 = t * t
    return alpha * t2 * t2 * (2.0 * q + 1.0)


def _pairs_within(points, xj, cut):
    """(i, j) index arrays of all point-particle pairs closer than cut (cell list)."""
    lo = np.minimum(points.min(axis=0), xj.min(axis=0)) - cut
    cells_j = np.floor((xj - lo) / cut).astype(np.int64)
    cells_p = np.floor((points - lo) / cut).astype(np.int64)
    dims = np.maximum(cells_j.max(axis=0), cells_p.max(axis=0)) + 3
    key_j = (cells_j[:, 0] * dims[1] + cells_j[:, 1]) * dims[2] + cells_j[:, 2]
    order = np.argsort(key_j, kind="stable")
    skey = key_j[order]
    out_i, out_j = [], []
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            for dz in (-1, 0, 1):
                c = cells_p + np.array([dx, dy, dz])
                key = (c[:, 0] * dims[1] + c[:, 1]) * dims[2] + c[:, 2]
                start = np.searchsorted(skey, key, side="left")
                stop = np.searchsorted(skey, key, side="right")
                cnt = stop - start
                tot = int(cnt.sum())
                if tot == 0:
                    continue
                ii = np.repeat(np.arange(len(points)), cnt)
                offs = np.arange(tot) - np.repeat(np.cumsum(cnt) - cnt, cnt)
                jj = order[np.repeat(start, cnt) + offs]
                out_i.append(ii)
                out_j.append(jj)
    if not out_i:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    ii = np.concatenate(out_i)
    jj = np.concatenate(out_j)
    d2 = np.sum((xj[jj] - points[ii]) ** 2, axis=1)
    keep = d2 < cut * cut
    return ii[keep], jj[keep]


def interpolate(points, xj, pj, h, volume=None, mass=None, rho=None, order=1, cond_max=1e8,
                chunk=20000):
    """Kernel interpolation of the particle values pj (at xj) at points (module docstring).

    volume: V_j (or mass and rho: V_j = m_j / rho_j); None = equal volumes.
    Returns an array of len(points); NaN where no particle is within 2h.
    """
    points = np.atleast_2d(np.asarray(points, float))
    xj = np.atleast_2d(np.asarray(xj, float))
    pj = np.asarray(pj, float)
    if len(pj) != len(xj):
        raise ValueError("pj and xj differ in length")
    if volume is None:
        if (mass is None) != (rho is None):
            raise ValueError("give both mass and rho (V = m/rho) or neither")
        volume = np.ones(len(xj)) if mass is None else np.asarray(mass, float) / np.asarray(rho, float)
    volume = np.asarray(volume, float)
    if order not in (0, 1):
        raise ValueError("order must be 0 (Shepard) or 1 (first-order MLS)")
    out = np.full(len(points), np.nan)
    if len(xj) == 0:
        return out
    for s in range(0, len(points), chunk):
        pts = points[s:s + chunk]
        ii, jj = _pairs_within(pts, xj, 2.0 * h)
        if len(ii) == 0:
            continue
        d = (xj[jj] - pts[ii]) / h                   # dimensionless offsets
        w = volume[jj] * wendland_c2(np.sqrt(np.sum(d * d, axis=1)) * h, h)
        npt = len(pts)
        sw = np.bincount(ii, w, npt)
        swp = np.bincount(ii, w * pj[jj], npt)
        with np.errstate(invalid="ignore", divide="ignore"):
            shep = swp / sw
        res = np.where(sw > 0, shep, np.nan)
        if order == 1:
            nnb = np.bincount(ii, minlength=npt)
            basis = np.column_stack([np.ones(len(ii)), d])   # (pairs, 4)
            M = np.empty((npt, 4, 4))
            r = np.empty((npt, 4))
            for a in range(4):
                r[:, a] = np.bincount(ii, w * basis[:, a] * pj[jj], npt)
                for b in range(a, 4):
                    M[:, a, b] = M[:, b, a] = np.bincount(ii, w * basis[:, a] * basis[:, b], npt)
            ok = (nnb >= 6) & (sw > 0)
            if np.any(ok):
                Mo = M[ok] / sw[ok, None, None]
                cond = np.linalg.cond(Mo)
                good = np.isfinite(cond) & (cond < cond_max)
                idx = np.flatnonzero(ok)[good]
                if len(idx):
                    sol = np.linalg.solve(M[idx], r[idx][..., None])[..., 0]
                    res[idx] = sol[:, 0]
        out[s:s + chunk] = res
    return out


def plane_grid(xmin, xmax, zmin, zmax, nx, nz, y=0.0):
    """Points (nz*nx, 3) of the vertical plane y = const (the central plane for y = 0),
    and the 1-D axes (x, z); reshape the interpolated values to (nz, nx)."""
    x = np.linspace(xmin, xmax, nx)
    z = np.linspace(zmin, zmax, nz)
    X, Z = np.meshgrid(x, z)
    pts = np.column_stack([X.ravel(), np.full(X.size, y), Z.ravel()])
    return pts, x, z


# ------------------------------------------------------------------------------ phases

def field_statistics(values, positions=None, h=None):
    """Spatial statistics of one pressure field (values at the particles): mean, std and,
    with positions and h, grad_rms = the rms over the particles of the first-order MLS
    gradient (Pa/m, :func:`mls_gradient`; particles where it is ill posed left out)."""
    v = np.asarray(values, float)
    st = {"mean": float(np.mean(v)), "std": float(np.std(v))}
    if positions is not None and h is not None:
        g2 = np.sum(mls_gradient(positions, v, h) ** 2, axis=1)
        st["grad_rms"] = float(np.sqrt(np.nanmean(g2))) if np.any(np.isfinite(g2)) else float("nan")
    return st


def mls_gradient(xj, pj, h):
    """First-order MLS gradient of the particle field at the particles (NaN where ill posed)."""
    xj = np.asarray(xj, float)
    pj = np.asarray(pj, float)
    ii, jj = _pairs_within(xj, xj, 2.0 * h)
    d = (xj[jj] - xj[ii]) / h
    w = wendland_c2(np.sqrt(np.sum(d * d, axis=1)) * h, h)
    n = len(xj)
    basis = np.column_stack([np.ones(len(ii)), d])
    M = np.empty((n, 4, 4))
    r = np.empty((n, 4))
    for a in range(4):
        r[:, a] = np.bincount(ii, w * basis[:, a] * pj[jj], n)
        for b in range(a, 4):
            M[:, a, b] = M[:, b, a] = np.bincount(ii, w * basis[:, a] * basis[:, b], n)
    g = np.full((n, 3), np.nan)
    ok = np.linalg.cond(M) < 1e8
    if np.any(ok):
        sol = np.linalg.solve(M[ok], r[ok][..., None])[..., 0]
        g[ok] = sol[:, 1:] / h
    return g


def detect_phases(eps, std, mean, threshold=0.1, hold=3, scale=None):
    """Transient, stable and unstable phases of the pore-pressure field against eps_a.

    The non-uniformity of the field at sample k is  nu_k = std_k / S, with std_k the
    spatial standard deviation of the pore pressure over the fluid particles and S a
    pressure scale: the largest change of the mean pore pressure over the record,
    max_k |mean_k - mean_0| (or ``scale`` if given, e.g. sigma3).  With tau = threshold:

    * transient: from the first sample to the start of the stable phase;
    * stable: starts at the first sample from which nu stays below tau for at least
      ``hold`` consecutive samples (the field is close to uniform: the fronts from the
      platens have passed); it ends where the unstable phase starts, or at the end;
    * unstable: starts at the first sample after the stable start from which nu stays
      above tau for ``hold`` consecutive samples while growing (nu at the last of them
      above nu at the first: the spatial variance grows, localisation); it lasts to the
      end of the record.

    Returns a dict {"transient": [eps0, eps1] | None, "stable": [...] | None,
    "unstable": [...] | None, "threshold", "hold", "scale", "nu": list}; a phase that is
    not found is None (no stable start: the whole record is transient).
    """
    eps = np.asarray(eps, float)
    std = np.asarray(std, float)
    mean = np.asarray(mean, float)
    if not (len(eps) == len(std) == len(mean)) or len(eps) == 0:
        raise ValueError("eps, std and mean must be non-empty and of the same length")
    if hold < 1:
        raise ValueError("hold must be >= 1")
    S = float(scale) if scale is not None else float(np.max(np.abs(mean - mean[0])))
    if not S > 0:
        S = float(np.max(std)) or 1.0
    nu = std / S
    n = len(eps)
    below = nu < threshold
    ks = None
    for k in range(n - hold + 1):
        if np.all(below[k:k + hold]):
            ks = k
            break
    res = {"threshold": threshold, "hold": hold, "scale": S, "nu": nu.tolist(),
           "transient": None, "stable": None, "unstable": None}
    if ks is None:
        res["transient"] = [float(eps[0]), float(eps[-1])]
        return res
    if ks > 0:
        res["transient"] = [float(eps[0]), float(eps[ks])]
    ku = None
    for k in range(ks + hold, n - hold + 1):
        if np.all(~below[k:k + hold]) and nu[k + hold - 1] > nu[k]:
            ku = k
            break
    if ku is None:
        res["stable"] = [float(eps[ks]), float(eps[-1])]
    else:
        res["stable"] = [float(eps[ks]), float(eps[ku])]
        res["unstable"] = [float(eps[ku]), float(eps[-1])]
    return res
