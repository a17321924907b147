"""Where a ``<mesh filename>`` or ``<texture filename>`` points, refusing every escape.

A file name resolves to an existing regular file under the URDF's folder, under a package dir,
or (for ``package://pkg/...``) under a folder named ``pkg`` beside the URDF, in a package dir or
among the URDF's ancestors. Symbolic links are resolved before the containment test, so neither
``..`` nor a symlink leads out.

:func:`check_file` applies the same test to a path no attribute names: a mesh path Pinocchio
already resolved, or a texture a Collada file references.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from urllib.parse import unquote, urlparse

from lxml import etree

from lcp_control.core.exceptions import RobotDescriptionError
from lcp_control.model.urdf.messages import Source, quote


def resolve(
    el: etree._Element, filename: str, source: Source, package_dirs: tuple[Path, ...]
) -> Path:
    """The real path of the file ``filename`` (an attribute of ``el``) names.

    Raises:
        RobotDescriptionError: An unknown package or URI scheme, a path outside the allowed
            folders, or a missing file.
    """
    folder = source.path.parent
    quoted = quote(filename)
    if "\x00" in filename:
        raise source.error(el, f"attribute filename={quoted}: contains a NUL character")
    if filename.startswith("package://"):
        rest = filename[len("package://") :]
        package, _, inner = rest.partition("/")
        if not package or not inner:
            raise source.error(el, f"filename={quoted}: expected package://<package>/<path>")
        candidates = [folder / package]
        candidates += [d / package for d in package_dirs]
        candidates += [a for a in folder.parents if a.name == package]
        candidates += [folder] if folder.name == package else []
        roots = [c for c in candidates if c.is_dir()]
        if not roots:
            searched = [str(folder), *(str(d) for d in package_dirs)]
            raise source.error(
                el, f"filename={quoted}: unknown package {quote(package)}; no folder of that "
                f"name in the URDF's folder, its ancestors or the package dirs {searched}; "
                "pass the folder that contains the package as a package dir"
            )
        for base in roots:
            target = _inside(el, filename, base, base / inner, source)
            if target is not None and target.is_file():
                return target
        raise source.error(
            el, f"filename={quoted}: mesh file not found in package {quote(package)} "
            f"(searched {[str(r) for r in roots]})"
        )
    if filename.startswith("file://"):
        parsed = urlparse(filename)
        if parsed.netloc not in ("", "localhost"):
            raise source.error(el, f"filename={quoted}: file:// URI with a host is refused")
        local = Path(unquote(parsed.path))
    elif "://" in filename:
        raise source.error(
            el, f"filename={quoted}: unsupported URI scheme; expected package://, file:// "
            "or a path relative to the URDF"
        )
    else:
        local = Path(filename)
    allowed = [folder, *package_dirs]
    candidate = local if local.is_absolute() else folder / local
    for base in allowed:
        target = _inside(el, filename, base, candidate, source, strict=False)
        if target is not None:
            if not target.is_file():
                raise source.error(el, f"filename={quoted}: mesh file not found")
            return target
    raise source.error(
        el, f"filename={quoted}: outside the URDF's folder and the package dirs; mesh files "
        f"must live under {[str(a) for a in allowed]}"
    )


def _inside(
    el: etree._Element,
    filename: str,
    base: Path,
    candidate: Path,
    source: Source,
    strict: bool = True,
) -> Path | None:
    """``candidate`` with symlinks resolved, if it stays under ``base``; else raise/None."""
    try:
        real = Path(os.path.realpath(candidate))
        inside = _under(real, base)
    except (OSError, ValueError):
        raise source.error(el, f"filename={quote(filename)}: cannot resolve the path") from None
    if inside:
        return real
    if strict:
        raise source.error(
            el, f"filename={quote(filename)}: resolves outside its package folder "
            f"{str(base)!r} ('..' or a symlink escapes it); refused"
        )
    return None


def check_file(path: Path, roots: Sequence[Path], what: str) -> Path:
    """The real path of the file ``path``, which no URDF attribute names (a mesh path Pinocchio
    already resolved, a texture a Collada file references), if it lies under one of ``roots``.

    Symbolic links are resolved before the containment test, as for a ``<mesh filename>``.

    Args:
        path: The file, absolute.
        roots: Folders it may lie under (symbolic links in them are resolved too).
        what: What the file is, to start the message (``"texture of part.dae"``).

    Raises:
        RobotDescriptionError: Naming ``what`` and ``path``: the path cannot be resolved, lies
            outside every root (what it resolves to and the roots are listed), or is not an
            existing file.
    """
    try:
        real = Path(os.path.realpath(path))
        inside = any(_under(real, root) for root in roots)
    except (OSError, ValueError):
        raise RobotDescriptionError(f"{what}: {path}: cannot resolve the path") from None
    if not inside:
        raise RobotDescriptionError(
            f"{what}: {path}{'' if real == path else f' (resolves to {real})'} "
            "lies outside the robot's folder and package folders "
            f"{[str(r) for r in roots]}"
        )
    if not real.is_file():
        raise RobotDescriptionError(f"{what}: no such file {path}")
    return real


def _under(real: Path, base: Path) -> bool:
    """Whether the resolved path ``real`` is ``base`` or lies below it (``base`` resolved)."""
    real_base = Path(os.path.realpath(base))
    return real == real_base or real_base in real.parents
