"""Clumps as their two spheres, for OVITO (or any viewer of LAMMPS dump files).

A DEMSPH clump is one LAMMPS atom: centre x, bounding radius R + a (atom radius), and in the
per-atom array d2_clump its unit axis e (columns 1-3) and half centre distance a (column 4)
(doc/clump_property.rst).  Its spheres have radius R = radius - a and centres x + a e and
x - a e; a single sphere has a = 0.  OVITO draws an atom as one sphere of its radius, so a
dump of the clump atoms shows the bounding spheres; this converter writes each clump as its
spheres instead.

    python -m demsph.ovito DUMP_IN DUMP_OUT [--property clump]

DUMP_IN: a dump custom text file (all its snapshots) or a dump h5 file (.h5, all its
snapshots) with the columns id, x, y, z (or xu, yu, zu), radius, d_clump[1] .. d_clump[4]
and optionally type.  DUMP_OUT: a dump custom text file with, per sphere,
``id mol type radius x y z``: id = 2 id_clump - 1 for the sphere at +a e and 2 id_clump for
the one at -a e (a single sphere keeps 2 id - 1), mol = the clump's atom id (OVITO reads it as
the Molecule Identifier: colour by it to see the clumps), type and radius of the sphere.
OVITO reads the file with its LAMMPS dump reader (columns mapped automatically).
"""

import argparse
import sys

import numpy as np

__all__ = ["clump_spheres", "read_text_dump", "read_h5_dump", "convert", "main"]


def clump_spheres(ids, x, axis, a, radius, types=None):
    """Spheres of the clumps: dict of arrays id, mol, type, radius, x (M x 3), sorted by id.

    ids (N), x (N x 3), axis (N x 3, unit), a (N, half centre distance), radius (N,
    bounding radius); types (N) or None (all 1)."""
    ids = np.asarray(ids, dtype=np.int64)
    x = np.asarray(x, dtype=float).reshape(-1, 3)
    e = np.asarray(axis, dtype=float).reshape(-1, 3)
    a = np.asarray(a, dtype=float)
    r = np.asarray(radius, dtype=float) - a
    t = np.ones(len(ids), dtype=np.int64) if types is None else np.asarray(types, dtype=np.int64)
    two = a > 0.0
    plus = x + a[:, None] * e
    minus = x[two] - a[two, None] * e[two]
    out = {"id": np.concatenate([2 * ids - 1, 2 * ids[two]]),
           "mol": np.concatenate([ids, ids[two]]),
           "type": np.concatenate([t, t[two]]),
           "radius": np.concatenate([r, r[two]]),
           "x": np.concatenate([plus, minus])}
    order = np.argsort(out["id"], kind="stable")
    return {k: v[order] for k, v in out.items()}


def read_text_dump(path):
    """Snapshots of a dump custom text file: list of (step, box_lines, {column: array})."""
    with open(path) as fh:
        lines = fh.read().splitlines()
    snaps, i = [], 0
    while i < len(lines):
        if not lines[i].startswith("ITEM: TIMESTEP"):
            i += 1
            continue
        step = int(lines[i + 1])
        n = int(lines[i + 3])
        box = lines[i + 4:i + 8]
        cols = lines[i + 8].split()[2:]
        rows = lines[i + 9:i + 9 + n]
        if len(rows) < n:
            break
        data = np.array([[float(v) for v in r.split()] for r in rows]).reshape(n, len(cols))
        snaps.append((step, box, {c: data[:, k] for k, c in enumerate(cols)}))
        i += 9 + n
    return snaps


def read_h5_dump(path):
    """Snapshots of a dump h5 file, in the same form as read_text_dump()."""
    import h5py
    snaps = []
    with h5py.File(path, "r") as f:
        if f.attrs.get("format") != "demsph-h5 1":
            raise ValueError(f"{path} is not a dump h5 file (format attribute)")
        for name in sorted(f["snapshots"]):
            g = f["snapshots"][name]
            lo, hi = g.attrs["boxlo"], g.attrs["boxhi"]
            box = ["ITEM: BOX BOUNDS pp pp pp"] + [f"{lo[k]:.17g} {hi[k]:.17g}" for k in range(3)]
            snaps.append((int(g.attrs["step"]), box, {c: g[c][:] for c in g}))
    return snaps


def _column(cols, *names):
    for n in names:
        if n in cols:
            return cols[n]
    raise KeyError(f"dump has none of the columns {names} (has {sorted(cols)})")


def convert(path_in, path_out, prop="clump"):
    """Write the spheres of every snapshot of path_in to path_out; returns the number of
    snapshots written."""
    snaps = read_h5_dump(path_in) if str(path_in).endswith(".h5") else read_text_dump(path_in)
    d = prop if prop.startswith("d_") else f"d_{prop}"
    with open(path_out, "w") as out:
        for step, box, cols in snaps:
            x = np.column_stack([_column(cols, "x", "xu"), _column(cols, "y", "yu"),
                                 _column(cols, "z", "zu")])
            e = np.column_stack([_column(cols, f"{d}[1]"), _column(cols, f"{d}[2]"),
                                 _column(cols, f"{d}[3]")])
            s = clump_spheres(_column(cols, "id"), x, e, _column(cols, f"{d}[4]"),
                              _column(cols, "radius"), cols.get("type"))
            out.write(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{len(s['id'])}\n")
            out.write("\n".join(box) + "\n")
            out.write("ITEM: ATOMS id mol type radius x y z\n")
            for k in range(len(s["id"])):
                xs = s["x"][k]
                out.write(f"{s['id'][k]} {s['mol'][k]} {s['type'][k]} {s['radius'][k]:.10g} "
                          f"{xs[0]:.10g} {xs[1]:.10g} {xs[2]:.10g}\n")
    return len(snaps)


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m demsph.ovito",
                                description="Write DEMSPH clumps as their two spheres for OVITO")
    p.add_argument("dump_in", help="dump custom text file or dump h5 file (.h5)")
    p.add_argument("dump_out", help="dump custom text file to write (id mol type radius x y z)")
    p.add_argument("--property", default="clump",
                   help="name of the clump array d2_NAME (default clump)")
    a = p.parse_args(argv)
    n = convert(a.dump_in, a.dump_out, a.property)
    print(f"{a.dump_out}: {n} snapshots")
    return 0


if __name__ == "__main__":
    sys.exit(main())
