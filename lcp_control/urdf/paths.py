"""Where a ``<mesh filename>`` or ``<texture filename>`` points, refusing every escape.

A file name resolves to an existing regular file under the URDF's folder, under a package dir,
or (for ``package://pkg/...``) under a folder named ``pkg`` beside the URDF, in a package dir or
among the URDF's ancestors. Symbolic links are resolved before the containment test, so neither
``..`` nor a symlink leads out.
"""

from __future__ import annotations

import os
from pathlib import Path
from urllib.parse import unquote, urlparse

from lxml import etree

from .messages import Source, quote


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
        real_base = Path(os.path.realpath(base))
        real = Path(os.path.realpath(candidate))
    except (OSError, ValueError):
        raise source.error(el, f"filename={quote(filename)}: cannot resolve the path") from None
    if real == real_base or real_base in real.parents:
        return real
    if strict:
        raise source.error(
            el, f"filename={quote(filename)}: resolves outside its package folder "
            f"{str(base)!r} ('..' or a symlink escapes it); refused"
        )
    return None
