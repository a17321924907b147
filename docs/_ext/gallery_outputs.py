"""How the gallery runs each script of ``examples/`` and which figures it shows.

Every example is a command-line script. Its module docstring states the one command the
documentation build runs, on a line of its own::

    Gallery run: ``python examples/long_run.py --duration 5 --out DIR``

sphinx-gallery executes the script as ``__main__`` with ``sys.argv`` set to the file name
followed by what :func:`reset_argv` returns: the stated arguments, with ``DIR`` replaced by a
fresh, empty folder of the build (``docs/_build/gallery-out/<script>``). The page therefore says
exactly how its output was made.

The examples draw on figures that belong to no pyplot window and write them as PNG files
(``lcp_control.core.files.write_figure``), so matplotlib's own scraper finds nothing open.
:func:`written_figures` is the gallery's image scraper instead: after the script ran it copies
every PNG the script wrote into its folder during this run (its folder's own first, then
those of subfolders, each by name), and the page shows those, each with its file's name as the
image's alternative text. Nothing from ``examples/figures/`` (stored outputs) is ever shown.
"""

from __future__ import annotations

import ast
import re
import shlex
import shutil
from pathlib import Path

#: The docstring line that states the gallery's command (the script's own name, then its
#: arguments; ``DIR`` is the output folder).
RUN_LINE = re.compile(r"^\s*Gallery run: ``python examples/(?P<file>[\w-]+\.py)(?P<args>[^`]*)``",
                      re.MULTILINE)
#: Where the examples write, below the documentation's source folder.
OUT_FOLDER = Path("_build") / "gallery-out"

_folders: dict[str, Path] = {}  # script name -> its output folder of this build
_shown: dict[str, set[Path]] = {}  # script name -> the PNGs already on its page


def stated_arguments(script: Path) -> list[str]:
    """The arguments the docstring of ``script`` states for the gallery (``DIR`` unreplaced)."""
    docstring = ast.get_docstring(ast.parse(script.read_text(encoding="utf-8"))) or ""
    match = RUN_LINE.search(docstring)
    if match is None:
        raise ValueError(
            f"{script}: its docstring states no gallery command; expected a line "
            f"'Gallery run: ``python examples/{script.name} [ARGUMENTS]``' (DIR for --out)")
    if match["file"] != script.name:
        raise ValueError(f"{script}: its 'Gallery run:' line names {match['file']!r}, "
                         f"expected {script.name!r}")
    return shlex.split(match["args"])


def reset_argv(gallery_conf: dict, script_vars: dict) -> list[str]:
    """sphinx-gallery's ``reset_argv``: the stated arguments, ``DIR`` a fresh folder.

    The script also gets the ``__doc__`` and ``__file__`` Python gives a script it runs
    (sphinx-gallery blanks the first and leaves out the second): the examples build their
    ``--help`` from the docstring and record their own file name.
    """
    script = Path(script_vars["src_file"])
    script_vars["example_globals"].update(
        __doc__=ast.get_docstring(ast.parse(script.read_text(encoding="utf-8")), clean=False),
        __file__=str(script))
    folder = Path(gallery_conf["src_dir"]) / OUT_FOLDER / script.stem
    if folder.exists():
        shutil.rmtree(folder)
    folder.mkdir(parents=True)
    _folders[script.name] = folder
    _shown[script.name] = set()
    return [str(folder) if argument == "DIR" else argument
            for argument in stated_arguments(script)]


def written_figures(block, block_vars: dict, gallery_conf: dict) -> str:
    """sphinx-gallery image scraper: the PNGs the script wrote in this run, not yet shown."""
    from sphinx_gallery.scrapers import figure_rst

    name = Path(block_vars["src_file"]).name
    folder = _folders.get(name)
    if folder is None or not folder.is_dir():
        return ""
    shown = _shown[name]
    # the script's own figures first (its folder's), then those of the study folders in it
    written = sorted((path for path in folder.rglob("*.png") if path not in shown),
                     key=lambda path: (len(path.relative_to(folder).parts), str(path)))
    parts = []
    for png, target in zip(written, block_vars["image_path_iterator"], strict=False):
        shutil.copyfile(png, target)
        shown.add(png)
        # one image a row, its alternative text the name the script gave the file
        parts.append(figure_rst([target], gallery_conf["src_dir"],
                                fig_titles=str(png.relative_to(folder))))
    return "".join(parts)
