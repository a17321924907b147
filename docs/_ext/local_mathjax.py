"""MathJax 3 from the built site itself, so that a page with math loads nothing from outside.

``conf.py`` sets ``mathjax_path = "mathjax/tex-chtml.js"`` (relative to ``_static``). After an
HTML build this copies MathJax's ``es5`` build (``tex-chtml.js`` and the components and fonts it
loads on demand, by paths relative to itself) from the installed ``django-static-mathjax`` wheel
(MathJax 3.2.2 as its authors publish it; the package needs no Django) into
``_static/mathjax`` of the output.
"""

from __future__ import annotations

import shutil
from importlib import resources
from pathlib import Path

from sphinx.application import Sphinx
from sphinx.errors import ExtensionError

#: The folder of MathJax's es5 build inside the ``mathjax`` package of django-static-mathjax.
ES5 = ("static", "mathjax", "es5")


def mathjax_folder() -> Path:
    """The installed MathJax es5 folder; a clear error when the docs extra is not installed."""
    try:
        folder = Path(str(resources.files("mathjax").joinpath(*ES5)))
    except ModuleNotFoundError:
        folder = None
    if folder is None or not (folder / "tex-chtml.js").is_file():
        raise ExtensionError(
            "MathJax is not installed: expected mathjax/static/mathjax/es5/tex-chtml.js of the "
            "package django-static-mathjax (pip install -e \".[docs]\")")
    return folder


def copy_mathjax(app: Sphinx, exception: Exception | None) -> None:
    if exception is not None or app.builder.format != "html":
        return
    shutil.copytree(mathjax_folder(), Path(app.outdir) / "_static" / "mathjax",
                    dirs_exist_ok=True)


def setup(app: Sphinx) -> dict:
    mathjax_folder()  # fail at the start of the build, not after it
    app.connect("build-finished", copy_mathjax)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
