"""Every LAMMPS snippet of the documentation runs (README.md, examples/*/README.md, doc/*.rst).

Blocks are found by their language tag:

* reStructuredText: ``.. code-block:: LAMMPS``;
* Markdown: fenced blocks with the info string ``lammps``.  A Markdown fence without an info
  string is an error (tag it ``sh``, ``text``, ``lammps``, ...), so that no LAMMPS block is
  skipped by accident.

A block that is not a complete input names a *context* on the line just before it:

* rst: the comment ``.. snippet-context: NAME`` (invisible in the rendered page);
* Markdown: ``<!-- snippet-context: NAME -->``.

The context is a small scene defined in CONTEXTS below: a preamble run before the block and
an epilogue run after it.  A block without a context must run alone; if it cannot, the test
fails and says which context to add.  Context ``syntax`` is for the Syntax templates of the
style pages (``fix ID group-ID nve/clump keyword value ...``): their commands and style names
are checked against the loaded plugin instead of being run.

Every ``run N`` of a block is shortened to at most MAX_STEPS steps.  After a block that
inserts atoms with ``create_atoms ... random N``, all N atoms must exist after the run.
"""
import os
import re
from pathlib import Path

import pytest

from conftest import ROOT, new_lammps

MAX_STEPS = 20

# ------------------------------------------------------------------------------ extraction
RST_DIRECTIVE = re.compile(r"^(\s*)\.\. code-block::\s*(\S+)\s*$")
RST_CONTEXT = re.compile(r"^\s*\.\. snippet-context:\s*(\S+)\s*$")
MD_FENCE = re.compile(r"^(\s*)```(.*)$")
MD_CONTEXT = re.compile(r"^\s*<!--\s*snippet-context:\s*(\S+)\s*-->\s*$")


def _previous_nonblank(lines, k):
    k -= 1
    while k >= 0 and not lines[k].strip():
        k -= 1
    return lines[k] if k >= 0 else ""


def rst_blocks(path):
    """(line, language, context, text) of every code-block of an rst file (line 1-based)."""
    lines = path.read_text().splitlines()
    out = []
    for k, line in enumerate(lines):
        m = RST_DIRECTIVE.match(line)
        if not m:
            continue
        indent = len(m.group(1))
        body = []
        j = k + 1
        while j < len(lines) and (not lines[j].strip() or
                                  len(lines[j]) - len(lines[j].lstrip()) > indent):
            body.append(lines[j])
            j += 1
        while body and not body[-1].strip():
            body.pop()
        nonblank = [b for b in body if b.strip()]
        cut = min((len(b) - len(b.lstrip()) for b in nonblank), default=0)
        text = "\n".join(b[cut:] for b in body).strip("\n")
        c = RST_CONTEXT.match(_previous_nonblank(lines, k))
        out.append((k + 1, m.group(2), c.group(1) if c else None, text))
    return out


def md_blocks(path):
    """(line, info string, context, text) of every fenced block of a Markdown file."""
    lines = path.read_text().splitlines()
    out = []
    k = 0
    while k < len(lines):
        m = MD_FENCE.match(lines[k])
        if not m:
            k += 1
            continue
        j = k + 1
        while j < len(lines) and not lines[j].strip().startswith("```"):
            j += 1
        c = MD_CONTEXT.match(_previous_nonblank(lines, k))
        out.append((k + 1, m.group(2).strip(), c.group(1) if c else None,
                    "\n".join(lines[k + 1:j])))
        k = j + 1
    return out


def doc_files():
    return ([ROOT / "README.md"] + sorted((ROOT / "examples").glob("*/README.md")) +
            sorted((ROOT / "doc").glob("*.rst")))


def all_blocks():
    """Every code block: (relative path, line, language, context, text)."""
    out = []
    for p in doc_files():
        rel = str(p.relative_to(ROOT))
        blocks = rst_blocks(p) if p.suffix == ".rst" else md_blocks(p)
        out += [(rel,) + b for b in blocks]
    return out


def lammps_blocks():
    return [b for b in all_blocks() if b[2].lower() == "lammps"]


# ------------------------------------------------------------------------------ contexts
_HEAD = """
units si
atom_style sphere
atom_modify map array
comm_modify vel yes
"""

# 2 atom types on a lattice, no clump data yet: type 1 (group grains) 50 bodies in the upper
# part, type 2 (group floor) one layer at the bottom; lattice spacing 6 mm > 5.4 mm bounding
# diameter of the 80 % clump, so nothing overlaps
_ATOMS = _HEAD + """
boundary p p f
region box block 0 0.03 0 0.03 0 0.03
create_box 2 box
lattice sc 6e-3 origin 0.5 0.5 0.5
region upper block INF INF INF INF 0.006 0.018 units box
region lower block INF INF INF INF 0 0.006 units box
create_atoms 1 region upper
create_atoms 2 region lower
group grains type 1
group floor type 2
timestep 1e-6
"""

# the same with clump geometry (d2_clump), masses and the grain contact
_BED = _ATOMS.replace("boundary p p f", "boundary p p f\nfix cl all property/atom d2_clump 4 ghost yes") + """
set_clump grains diameter 4.5e-3 overlap 0.8 axis random 11 material khalili2024.demsph grain
set_clump floor diameter 4.5e-3 single material khalili2024.demsph grain
pair_style granular/clump
pair_coeff * * file khalili2024.demsph grain grain
"""


def _sph(roles):
    """Periodic box of 28 mm with fluid particles on a 3.5 mm lattice (h = 6.97 mm = 2 dx),
    a bottom layer of boundary particles if a type has that role, and 4 clumps."""
    nt = len(roles)
    tf, ts = roles.index("fluid") + 1, roles.index("solid") + 1
    s = _HEAD + f"""
boundary p p p
fix cl all property/atom d2_clump 4 ghost yes
region box block 0 0.028 0 0.028 0 0.028
create_box {nt} box
lattice sc 3.5e-3 origin 0.5 0.5 0.5
create_atoms {tf} box
set type {tf} diameter 1e-3
set type {tf} mass 4.2875e-5
"""
    if "boundary" in roles:
        tb = roles.index("boundary") + 1
        s += f"""region bl block INF INF INF INF 0 3.5e-3 units box
set region bl type {tb}
group bnd type {tb}
"""
    s += f"""create_atoms {ts} single 0.007 0.007 0.012 units box
create_atoms {ts} single 0.021 0.007 0.012 units box
create_atoms {ts} single 0.007 0.021 0.019 units box
create_atoms {ts} single 0.021 0.021 0.019 units box
group fluid type {tf}
group grains type {ts}
set_clump grains diameter 4.5e-3 overlap 0.8 axis random 5 material khalili2024.demsph grain
timestep 1e-6
"""
    return s


_SPH_EPI = """
fix demsph_snippet_nf fluid nve
fix demsph_snippet_ng grains nve/clump
run 5
"""

# the triaxial specimen of python -m demsph.specimen (defaults: 200 clumps, grid 28 x 45 from
# atom 201, top platen at 0.04845 m) as in examples/triaxial_drained, before any fix
_MEMBRANE = _HEAD + """
boundary f f f
fix cl all property/atom d2_clump 4 ghost yes
read_data data.specimen fix cl NULL Clumps
group grains type 1
group memb type 2
set_clump grains material khalili2024.demsph grain
set type 2 density 5e5
pair_style granular/clump
pair_coeff * * file khalili2024.demsph grain membrane
neighbor 0.5e-3 bin
fix ig grains nve/clump damp 0.7
timestep 8e-7
"""

# name -> (preamble, epilogue, what the block may rely on)
CONTEXTS = {
    "clump-atoms": (_ATOMS, "run 10", "2 types, groups grains (type 1) and floor (type 2), "
                    "no d2 array, no set_clump, no pair style"),
    "clump-bed": (_BED, "run 10", "clump-atoms + fix cl (d2_clump), set_clump, "
                  "pair granular/clump with material grain"),
    "sph-fluid-solid": (_sph(["fluid", "solid"]), _SPH_EPI,
                        "types 1 fluid, 2 grains (groups fluid, grains), periodic, no pair style"),
    "sph-fluid-boundary-solid": (_sph(["fluid", "boundary", "solid"]), _SPH_EPI,
                                 "types 1 fluid, 2 boundary (group bnd), 3 grains, no pair style"),
    "membrane": (_MEMBRANE, "run 5", "the triaxial specimen of demsph.specimen, types 1 "
                 "grains, 2 membrane (groups grains, memb), pair granular/clump"),
    "membrane-data": (_HEAD + "boundary f f f\nfix cl all property/atom d2_clump 4 ghost yes\n",
                      """set_clump grains material khalili2024.demsph grain
set type 2 density 5e5
fix ig grains nve/clump damp 0.7
fix im memb nve/clump damp 0.7
timestep 8e-7
run 5""", "header before read_data of data.specimen and sph.data (dx 3.5 mm, 4 layers)"),
    "syntax": (None, None, "a Syntax template: command and style names are checked"),
}


# ------------------------------------------------------------------------------ running
RUN_LINE = re.compile(r"^(\s*run\s+)(\d+)(.*)$", re.M)
RANDOM_INSERT = re.compile(r"^\s*create_atoms\s+\S+\s+random\s+(\d+)", re.M)


def shorten_runs(text):
    return RUN_LINE.sub(lambda m: f"{m.group(1)}{min(int(m.group(2)), MAX_STEPS)}{m.group(3)}",
                        text)


def logical_lines(text):
    """Input lines with '&' continuations joined and comments removed."""
    out, cur = [], ""
    for line in text.splitlines():
        line = line.split("#", 1)[0].rstrip()
        if line.endswith("&"):
            cur += line[:-1] + " "
            continue
        cur += line
        if cur.strip():
            out.append(cur.split())
        cur = ""
    return out


def check_syntax(L, text):
    """A Syntax template: every command is a LAMMPS command and every style is registered."""
    problems = []
    for w in logical_lines(text):
        cmd = w[0]
        if cmd == "pair_style" and not L.has_style("pair", w[1]):
            problems.append(f"pair style {w[1]} is not registered")
        elif cmd == "fix" and (len(w) < 4 or not L.has_style("fix", w[3])):
            problems.append(f"fix style in '{' '.join(w)}' is not registered")
        elif cmd == "dump" and (len(w) < 4 or not L.has_style("dump", w[3])):
            problems.append(f"dump style in '{' '.join(w)}' is not registered")
        elif cmd not in ("pair_style", "pair_coeff", "fix", "fix_modify", "compute", "dump",
                         "dump_modify") \
                and not L.has_style("command", cmd):
            problems.append(f"'{cmd}' is not a LAMMPS command")
    return problems


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    """A directory with the data files the membrane contexts read."""
    from demsph.specimen import main as specimen_main
    d = tmp_path_factory.mktemp("snippets")
    cwd = os.getcwd()
    os.chdir(d)
    try:
        specimen_main(["--sph", "3.5e-3", "--layers", "4"])
    finally:
        os.chdir(cwd)
    return d


BLOCKS = lammps_blocks()


def test_blocks_are_found_and_tagged():
    """The extractor finds the LAMMPS blocks, Markdown fences carry an info string, and every
    context named in the documentation exists."""
    assert len(BLOCKS) >= 15, f"only {len(BLOCKS)} LAMMPS blocks found"
    untagged = [f"{f}:{n}" for f, n, lang, ctx, _ in all_blocks() if not lang]
    assert not untagged, ("fenced blocks without an info string (tag them lammps, sh, text, "
                          f"...): {untagged}")
    unknown = [f"{f}:{n} ({ctx})" for f, n, _, ctx, _ in all_blocks() if ctx and ctx not in CONTEXTS]
    assert not unknown, f"unknown snippet-context: {unknown}; defined: {sorted(CONTEXTS)}"
    stray = [f"{f}:{n}" for f, n, lang, ctx, _ in all_blocks() if ctx and lang.lower() != "lammps"]
    assert not stray, f"snippet-context before a block that is not LAMMPS input: {stray}"


def run_block(L, text, ctx):
    """Run a block in its context; return (error message or None, the block as run)."""
    pre, epi = ("", "") if ctx is None else CONTEXTS[ctx][:2]
    body = shorten_runs(text)
    try:
        L.commands_string(f"{pre}\n{body}\n{epi}\n")
    except Exception as exc:  # LAMMPS errors arrive as exceptions of the Python module
        return str(exc), body
    return None, body


@pytest.mark.parametrize("block", BLOCKS, ids=[f"{b[0]}:{b[1]}" for b in BLOCKS])
def test_snippet_runs(block, workdir, monkeypatch):
    path, line, _, ctx, text = block
    where = f"{path}:{line}"
    monkeypatch.chdir(workdir)
    L = new_lammps()
    try:
        if ctx == "syntax":
            problems = check_syntax(L, text)
            assert not problems, f"{where}: {problems}"
            return
        err, body = run_block(L, text, ctx)
        if err is not None:
            hint = ("it has no snippet-context: if it is a fragment, put "
                    "'.. snippet-context: NAME' (rst) or '<!-- snippet-context: NAME -->' (md) "
                    f"before it, NAME one of {sorted(CONTEXTS)}") if ctx is None else \
                f"context {ctx}: {CONTEXTS[ctx][2]}"
            pytest.fail(f"{where} fails ({hint}):\n{err}\n--- block as run ---\n{body}")
        for m in RANDOM_INSERT.finditer(body):
            n = int(m.group(1))
            natoms = L.get_natoms()
            assert natoms >= n, f"{where}: create_atoms random {n} left {natoms} atoms after the run"
    finally:
        L.close()


def test_extractor_and_failure_modes(tmp_path, monkeypatch):
    """The extractor sees contexts, tags and line numbers; a fragment without a context
    fails instead of being skipped; a wrong style name in a Syntax template is caught."""
    rst = tmp_path / "page.rst"
    rst.write_text("Title\n=====\n\n.. snippet-context: clump-bed\n.. code-block:: LAMMPS\n\n"
                   "   pair_coeff * * file khalili2024.demsph grain grain\n\n"
                   ".. code-block:: sh\n\n   ls\n\n  .. code-block:: LAMMPS\n\n"
                   "     pair_coeff * * file khalili2024.demsph grain grain\n")
    b = rst_blocks(rst)
    assert [(n, lang, ctx) for n, lang, ctx, _ in b] == \
        [(5, "LAMMPS", "clump-bed"), (9, "sh", None), (13, "LAMMPS", None)]
    assert b[2][3] == "pair_coeff * * file khalili2024.demsph grain grain"
    md = tmp_path / "page.md"
    md.write_text("x\n\n<!-- snippet-context: membrane -->\n```lammps\nrun 5\n```\n\n```\nls\n```\n")
    assert [(n, lang, ctx) for n, lang, ctx, _ in md_blocks(md)] == \
        [(4, "lammps", "membrane"), (8, "", None)]
    assert shorten_runs("run 1000\nrun 5 post no\n") == f"run {MAX_STEPS}\nrun 5 post no\n"
    monkeypatch.chdir(tmp_path)
    L = new_lammps()
    try:
        err, _ = run_block(L, b[2][3], None)
        assert err is not None, "a pair_coeff line without a box ran alone"
        assert check_syntax(L, "fix ID group-ID nve/clumps keyword value ...")
        assert check_syntax(L, "pair_style granular/clumps keyword value ...")
        assert not check_syntax(L, "set_clump group-ID keyword values ...")
    finally:
        L.close()
