"""Contact fabric of a clump packing from compute contact/local/clump.

The rows of ``compute ID group contact/local/clump`` (doc/compute_contact_local_clump.rst),
written by ``dump ID group local N FILE c_ID[*]``, are one per touching sphere-sphere
sub-contact: ids of the two clumps, contact point, unit normal n, branch vector, normal force
fn, tangential force, sliding flag, overlap.

Definitions used here
---------------------
Fabric tensor (Satake 1982; Oda 1982), over the contacts c with weights w_c (1 by default,
or e.g. the normal force for a force-weighted fabric)::

    phi_ij = sum_c w_c n_i n_j / sum_c w_c          (symmetric, trace 1)

It is even in n, so the sign convention of the normal does not matter.  Isotropic normals
give phi = I/3.

Anisotropy: the deviatoric fabric phi' = phi - I/3 and its scalar invariant::

    a = sqrt(3/2 phi'_ij phi'_ij)

which is 0 for an isotropic fabric, equals |phi_1 - phi_3| for a fabric that is axially
symmetric (principal values phi_1, phi_3, phi_3) and 1 when all normals are parallel.
axial_anisotropy() gives the signed version along a loading axis k::

    a_k = phi_kk - (trace phi - phi_kk) / 2

(positive when contacts gather along the axis, as in triaxial compression along z).
The second-order Fourier coefficient of the normal density E(n) = (1 + a_ij n_i n_j)/(4 pi)
used by e.g. Rothenburg & Bathurst is a_ij = (15/2) phi'_ij: multiply by 15/2 to compare.

Command line: python -m demsph.fabric CONTACTS.dump [--log log.lammps --strain COLUMN]
"""

import argparse
import re
import sys

import numpy as np

__all__ = ["COLUMNS", "fabric_tensor", "deviator", "anisotropy", "axial_anisotropy",
           "read_contacts", "fabric_series", "anisotropy_vs_strain", "read_thermo", "main"]

# the columns of compute contact/local/clump, in order (1-based in LAMMPS: c_ID[1] ... [17])
COLUMNS = ["id1", "id2", "px", "py", "pz", "nx", "ny", "nz", "bx", "by", "bz", "fn",
           "ftx", "fty", "ftz", "slip", "overlap"]


def fabric_tensor(normals, weights=None):
    """phi_ij = sum w n_i n_j / sum w over the rows of normals (N x 3, normalised here).

    Returns a 3x3 array; NaN-filled if there are no contacts (or all weights are 0)."""
    n = np.asarray(normals, dtype=float).reshape(-1, 3)
    if len(n) == 0:
        return np.full((3, 3), np.nan)
    n = n / np.linalg.norm(n, axis=1)[:, None]
    w = np.ones(len(n)) if weights is None else np.asarray(weights, dtype=float).reshape(-1)
    if w.shape != (len(n),):
        raise ValueError(f"weights: {w.shape[0]} values for {len(n)} normals")
    total = w.sum()
    if total == 0.0:
        return np.full((3, 3), np.nan)
    return np.einsum("c,ci,cj->ij", w, n, n) / total


def deviator(phi):
    """phi - tr(phi)/3 I."""
    phi = np.asarray(phi, dtype=float)
    return phi - np.trace(phi) / 3.0 * np.eye(3)


def anisotropy(phi):
    """a = sqrt(3/2 phi':phi'), phi' the deviator of the fabric tensor (0 isotropic, 1 all
    normals parallel, |phi_1 - phi_3| for an axially symmetric fabric)."""
    d = deviator(phi)
    return float(np.sqrt(1.5 * np.sum(d * d)))


def axial_anisotropy(phi, axis=2):
    """Signed anisotropy along axis k: phi_kk - (tr phi - phi_kk)/2."""
    phi = np.asarray(phi, dtype=float)
    return float(phi[axis, axis] - 0.5 * (np.trace(phi) - phi[axis, axis]))


_BRACKET = re.compile(r"^c_[^\[]+\[(\d+)\]$")


def read_contacts(path):
    """Snapshots of a dump local file of compute contact/local/clump.

    The columns are found from the header (c_ID[k] is column k of COLUMNS); a file written
    with another set of columns must have them in the order of COLUMNS.  Returns
    {step: {name: array}} with id1, id2, slip as int arrays and point, normal, branch, ft as
    N x 3 arrays besides the single columns."""
    out = {}
    with open(path) as fh:
        lines = fh.read().splitlines()
    i = 0
    while i < len(lines):
        if not lines[i].startswith("ITEM: TIMESTEP"):
            i += 1
            continue
        step = int(lines[i + 1])
        n = int(lines[i + 3])
        header = lines[i + 8].split()
        if header[:2] != ["ITEM:", "ENTRIES"]:
            raise ValueError(f"{path}: step {step} is not a dump local snapshot")
        names = header[2:]
        cols = []
        for k, name in enumerate(names):
            m = _BRACKET.match(name)
            cols.append(COLUMNS[int(m.group(1)) - 1] if m and int(m.group(1)) <= len(COLUMNS)
                        else COLUMNS[k] if k < len(COLUMNS) else name)
        rows = lines[i + 9:i + 9 + n]
        if len(rows) < n:
            break                        # a snapshot cut by a killed run
        data = np.array([[float(v) for v in r.split()] for r in rows]).reshape(n, len(names))
        snap = {c: data[:, k] for k, c in enumerate(cols)}
        for c in ("id1", "id2", "slip"):
            if c in snap:
                snap[c] = snap[c].astype(np.int64)
        for vec, keys in (("point", ("px", "py", "pz")), ("normal", ("nx", "ny", "nz")),
                          ("branch", ("bx", "by", "bz")), ("ft", ("ftx", "fty", "ftz"))):
            if all(k in snap for k in keys):
                snap[vec] = np.column_stack([snap[k] for k in keys])
        out[step] = snap
        i += 9 + n
    return out


def _keep_rows(snap, keep):
    if keep is None:
        return np.ones(len(snap["normal"]), dtype=bool)
    keep = np.asarray(sorted(keep))
    return np.isin(snap["id1"], keep) & np.isin(snap["id2"], keep)


def fabric_series(contacts, weight=None, keep=None, axis=2):
    """Fabric per snapshot of read_contacts() output (or a dump local path).

    weight: None (every contact counts 1) or "fn" (force-weighted fabric); keep: atom ids
    whose mutual contacts count (e.g. the grains, leaving out the membrane nodes).
    Returns a dict of arrays: step, ncontacts, a (anisotropy), a_axial (along axis),
    phi (nsnap x 3 x 3)."""
    if isinstance(contacts, (str, bytes)) or hasattr(contacts, "__fspath__"):
        contacts = read_contacts(contacts)
    steps = sorted(contacts)
    out = {"step": np.array(steps, dtype=np.int64), "ncontacts": [], "a": [], "a_axial": [],
           "phi": []}
    for s in steps:
        snap = contacts[s]
        sel = _keep_rows(snap, keep)
        w = None if weight is None else np.asarray(snap[weight])[sel]
        phi = fabric_tensor(snap["normal"][sel], w)
        out["phi"].append(phi)
        out["ncontacts"].append(int(sel.sum()))
        out["a"].append(anisotropy(phi) if sel.any() else np.nan)
        out["a_axial"].append(axial_anisotropy(phi, axis) if sel.any() else np.nan)
    for k in ("ncontacts", "a", "a_axial", "phi"):
        out[k] = np.array(out[k])
    return out


def read_thermo(path):
    """Thermo rows of a LAMMPS log file: dict column -> array (all runs concatenated;
    columns missing from a run are NaN there)."""
    rows, header = [], None
    with open(path) as fh:
        for line in fh:
            w = line.split()
            if w and w[0] == "Step":
                header = w
                continue
            if line.startswith("Loop time"):
                header = None
                continue
            if header and len(w) == len(header):
                try:
                    rows.append(dict(zip(header, map(float, w))))
                except ValueError:
                    pass
    keys = sorted({k for r in rows for k in r})
    return {k: np.array([r.get(k, np.nan) for r in rows]) for k in keys}


def anisotropy_vs_strain(contacts, strain, column=None, weight=None, keep=None, axis=2):
    """Anisotropy against the axial strain eps_a over a series.

    contacts: read_contacts() output or a dump local path.  strain: {step: eps_a}, a pair of
    arrays (steps, eps_a), or a LAMMPS log path with the thermo column holding eps_a
    (e.g. column="c_tx[3]" of compute triaxial).  Snapshots without a strain value are
    left out.  Returns a dict of arrays: step, eps_a, a, a_axial, ncontacts."""
    if isinstance(strain, dict):
        table = dict(strain)
    elif isinstance(strain, (str, bytes)) or hasattr(strain, "__fspath__"):
        if column is None:
            raise ValueError("strain from a log file needs column=THERMO_COLUMN")
        th = read_thermo(strain)
        if column not in th:
            raise KeyError(f"thermo column {column} not in {strain} (columns: {sorted(th)})")
        table = {int(s): e for s, e in zip(th["Step"], th[column]) if np.isfinite(e)}
    else:
        steps, eps = strain
        table = {int(s): float(e) for s, e in zip(steps, eps)}
    fs = fabric_series(contacts, weight=weight, keep=keep, axis=axis)
    sel = np.array([int(s) in table for s in fs["step"]], dtype=bool)
    return {"step": fs["step"][sel], "eps_a": np.array([table[int(s)] for s in fs["step"][sel]]),
            "a": fs["a"][sel], "a_axial": fs["a_axial"][sel], "ncontacts": fs["ncontacts"][sel]}


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m demsph.fabric", description=__doc__.split("\n")[0])
    p.add_argument("contacts", help="dump local file of compute contact/local/clump")
    p.add_argument("--log", help="LAMMPS log with the axial strain in a thermo column")
    p.add_argument("--strain", help="thermo column of eps_a (with --log)")
    p.add_argument("--weight", choices=["fn"], help="force-weighted fabric")
    a = p.parse_args(argv)
    if a.log:
        r = anisotropy_vs_strain(a.contacts, a.log, column=a.strain, weight=a.weight)
        print("# step eps_a a a_axial ncontacts")
        for row in zip(r["step"], r["eps_a"], r["a"], r["a_axial"], r["ncontacts"]):
            print("%d %.8g %.8g %.8g %d" % row)
    else:
        r = fabric_series(a.contacts, weight=a.weight)
        print("# step a a_axial ncontacts")
        for row in zip(r["step"], r["a"], r["a_axial"], r["ncontacts"]):
            print("%d %.8g %.8g %d" % row)
    return 0


if __name__ == "__main__":
    sys.exit(main())
