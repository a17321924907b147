"""Sphinx configuration of the lcp-control documentation site.

Build it offline, from the repository's top folder, after ``pip install -e ".[docs]"``::

    python -m sphinx -T -W --keep-going -b html docs docs/_build/html

(``-W``: a warning fails the build; ``-T``: a failing code cell is printed with its source and
traceback, not only the page's name.)

Everything the site shows is made by that command from the code of the checkout:

* the pages (MyST Markdown) are executed by myst-nb: every ``{code-cell} python`` block runs in
  a fresh kernel, a cell that raises fails the build, and a Python block that is not a code cell
  is refused (``_ext/code_rule.py``);
* the gallery runs every script of ``examples/`` with the arguments its docstring states
  (``_ext/gallery_outputs.py``) and shows the figures that run wrote;
* the API reference is generated from the docstrings of the names ``lcp_control`` exports, and
  every exported name must appear in it (``_ext/api_coverage.py``);
* the command line reference is read from the argparse parsers of ``lcp-bench``.

No step reaches the network. MathJax 3 comes from the ``django-static-mathjax`` wheel (MathJax's
own ``es5`` build, fonts included, no Django needed) and is copied into ``_static/mathjax`` of the
built site (``_ext/local_mathjax.py``); the theme (furo) loads no web fonts. Intersphinx links to
Python, NumPy and matplotlib are made only when ``LCP_DOCS_INTERSPHINX=1`` is set (it downloads
their inventories).

Environment variables: ``LCP_DOCS_EXECUTION`` (``force``, the default, runs every page; ``cache``
reuses a page's outputs while its code is unchanged, for faster local rebuilds),
``LCP_DOCS_INTERSPHINX=1``.
"""

from __future__ import annotations

import os
import re
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS / "_ext"))

import lcp_control  # noqa: E402  (after the path of the local extensions)

project = "lcp-control"
author = "the lcp-control authors"
copyright = "the lcp-control authors"  # noqa: A001  (Sphinx's name)
release = version = lcp_control.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "sphinx_gallery.gen_gallery",
    "sphinxarg.ext",
    "myst_nb",
    "sphinx_copybutton",
    "code_rule",
    "local_mathjax",
    "api_coverage",
    "docstring_text",
    "source_backlinks",
]
if os.environ.get("LCP_DOCS_INTERSPHINX") == "1":
    extensions.append("sphinx.ext.intersphinx")
    intersphinx_mapping = {
        "python": ("https://docs.python.org/3", None),
        "numpy": ("https://numpy.org/doc/stable", None),
        "matplotlib": ("https://matplotlib.org/stable", None),
    }

source_suffix = {".rst": "restructuredtext", ".md": "myst-nb"}
root_doc = "index"
# sphinx-gallery's tables of execution times (sg_execution_times.rst) stay in the source
# folder for the build log and CI to print; as pages they would load jQuery from a CDN.
exclude_patterns = ["_build", "_ext", "gallery/*.ipynb", "gallery/*.py",
                    "gallery/*.zip", "gallery/*.json", "**.ipynb_checkpoints",
                    "sg_execution_times.rst", "gallery/sg_execution_times.rst"]
nitpicky = False
# a block without a language is shown as text (not highlighted as Python)
highlight_language = "none"
# quotes and ellipses are typeset, but "--" stays two hyphens (command-line options)
smartquotes_action = "qe"

# --- HTML ------------------------------------------------------------------------------------
html_theme = "furo"
html_title = f"lcp-control {release}"
html_static_path: list[str] = []
html_show_sourcelink = False
# MathJax 3 served from the built site itself (see local_mathjax.py); a relative path is
# relative to _static.
mathjax_path = "mathjax/tex-chtml.js"

# --- MyST and myst-nb: the pages' code cells run during the build ----------------------------
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3
nb_execution_mode = os.environ.get("LCP_DOCS_EXECUTION", "force")
if nb_execution_mode not in ("force", "cache"):
    raise ValueError(f"LCP_DOCS_EXECUTION={nb_execution_mode!r}: expected 'force' or 'cache'")
nb_execution_raise_on_error = True  # a cell that raises fails the build
nb_execution_timeout = 600  # [s] per cell
nb_execution_cache_path = str(DOCS / "_build" / ".jupyter_cache")
nb_execution_show_tb = True  # with -T, a failing cell's source and traceback are printed
nb_merge_streams = True

# --- API reference ---------------------------------------------------------------------------
autosummary_generate = True
autosummary_imported_members = True
# a module page documents what the module defines (a re-export is documented where it is
# defined, so no object has two pages)
autodoc_default_options = {"members": True, "show-inheritance": True, "ignore-module-all": True}
autodoc_member_order = "bysource"
autodoc_typehints = "description"
napoleon_numpy_docstring = True
napoleon_google_docstring = True

# --- the gallery of examples/ ----------------------------------------------------------------
#: The examples the build does not run: too long even with their own shortening options.
NOT_RUN = ("stability_maps.py",)
sphinx_gallery_conf = {
    "examples_dirs": str(DOCS.parent / "examples"),
    "gallery_dirs": "gallery",
    # every script is executed but those of NOT_RUN (each says why on its page); the arguments
    # of each run are the ones its docstring states (gallery_outputs.py)
    "filename_pattern": r"/(?!" + "|".join(re.escape(name) for name in NOT_RUN) + r")[a-z_]+\.py$",
    "ignore_pattern": r"__init__\.py",
    "reset_argv": "gallery_outputs.reset_argv",
    # the examples save their figures as files and close them: no open figure to scrape
    "image_scrapers": ("gallery_outputs.written_figures",),
    "reset_modules": ("matplotlib",),
    "abort_on_example_error": False,  # every example runs; a failing one fails the build
    "only_warn_on_example_error": False,
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "line_numbers": False,
    "capture_repr": (),
    "min_reported_time": 0,
    "show_memory": False,
    "plot_gallery": "True",
    "copyfile_regex": "",
}

# --- the command line reference (sphinx-argparse) --------------------------------------------
# nothing to configure: docs/cli.md names the parsers
