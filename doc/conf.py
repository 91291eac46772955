# Sphinx configuration for the DEMSPH documentation: sphinx-build -b html doc doc/_build
project = "DEMSPH"
version = release = "0.1"
root_doc = "index"
extensions = ["sphinx.ext.mathjax"]
exclude_patterns = ["_build"]
html_theme = "alabaster"


def setup(app):
    # the pages use LAMMPS's "code-block:: LAMMPS" convention; render it as plain text
    from pygments.lexers.special import TextLexer
    from sphinx.highlighting import lexers

    lexers["LAMMPS"] = TextLexer()
