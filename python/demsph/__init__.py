"""DEMSPH Python helpers (pre-processing for the DEMSPH LAMMPS plugin).

demsph.clumps
    Random, overlap-free placement of two-sphere clumps in a box or a vertical cylinder
    and a LAMMPS data-file writer (``Atoms # sphere`` plus a ``Clumps`` section for
    ``fix property/atom d2_clump 4``).  Command line: ``python -m demsph.clumps --help``.

demsph.specimen
    Triaxial specimens with their membrane (``python -m demsph.specimen --help``).

demsph.triaxial
    The triaxial workflow from a TOML config through the lammps module under mpi4py
    (``mpirun -np 2 ... python -m demsph.triaxial CONFIG.toml``).

demsph.plots
    Curves, stress paths, pore-pressure maps and summary.json of triaxial runs
    (``python -m demsph.plots RUN_DIR``).

demsph.fields
    Readers of SPH snapshots (dump custom text, demsph-h5), the solver's Wendland C2
    interpolation, phases of the pore-pressure field.

demsph.fabric
    Fabric tensor and anisotropy of the contact normals of compute contact/local/clump,
    reader of its dump local files, anisotropy against eps_a (``python -m demsph.fabric``).

demsph.ovito
    Clumps as their two spheres in a dump file for OVITO (``python -m demsph.ovito IN OUT``).

The names below are imported lazily, so that ``python -m demsph.clumps`` does not import
the module twice.
"""

__all__ = ["Box", "Cylinder", "ClumpSet", "PlacementError", "clump_volume", "union_properties",
           "grading_counts", "generate_clumps", "write_data"]


def __getattr__(name):
    if name in __all__:
        from . import clumps
        return getattr(clumps, name)
    raise AttributeError(f"module 'demsph' has no attribute {name!r}")
