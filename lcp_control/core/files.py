"""Atomic files: the study's run and results files, the figures and ``summary.json`` are all
written with :func:`write_atomic`.

A file is written to a hidden temporary file in its own folder, flushed to disk, then renamed
over the target with ``os.replace`` (atomic on POSIX and Windows within one file system). A
reader, or a process killed at any instant, sees either the old file or the whole new one,
never a part; a kill between the two steps leaves only a hidden ``.<name>.<pid>.<random>.tmp``
that :data:`TEMPORARY_GLOB` matches and no result glob does.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import sys
import urllib.parse
import uuid
from pathlib import Path

#: Matches the temporary files :func:`write_atomic` leaves behind when killed mid-write.
TEMPORARY_GLOB = ".*.tmp"


#: Characters a file stem keeps as they are, beside letters, digits and ``_.-~`` (a sweep's
#: ``@gamma=1e+20``, a law's ``[gain=2.0]``); every other is percent-encoded.
_STEM_SAFE = "=@+,[]"


def file_stem(text: str) -> str:
    """``text`` as a file-name stem on every system: a law's ``"mylaws:pd"`` becomes
    ``"mylaws%3Apd"`` (a colon opens an alternate data stream on Windows). Injective, so two
    runs never share a file; names of letters, digits and ``_.-~=@+,[]`` are kept as they are.
    """
    return urllib.parse.quote(text, safe=_STEM_SAFE)


def write_atomic(path: str | os.PathLike[str], data: str | bytes) -> Path:
    """Write ``data`` (text is UTF-8 encoded) to ``path`` atomically; return the path.

    The folder must exist. Raises what ``open``/``os.replace`` raise (``OSError``); the
    temporary file is removed then, and the old ``path`` is left untouched.
    """
    path = Path(path)
    raw = data.encode("utf-8") if isinstance(data, str) else data
    # Created by open() so the umask applies (mkstemp would make it 0600).
    tmp = path.parent / f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp"
    try:
        with open(tmp, "xb") as handle:
            handle.write(raw)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    return path


def json_text(value: object) -> str:
    """``value`` as the toolkit's JSON text: indented, NaN/Infinity kept (as Python writes
    them), newline-terminated."""
    return json.dumps(value, indent=2, allow_nan=True) + "\n"


def write_json(path: str | os.PathLike[str], payload: object) -> Path:
    """Write ``payload`` as JSON (:func:`json_text`) atomically; return the path."""
    return write_atomic(path, json_text(payload))


def write_figure(path: str | os.PathLike[str], figure, dpi: int = 130) -> Path:
    """Render a matplotlib ``figure`` as PNG at ``dpi``, write it atomically and close it (a
    figure of pyplot's is closed there; the toolkit's own figures belong to no window)."""
    buffer = io.BytesIO()
    try:
        figure.savefig(buffer, format="png", dpi=dpi)
    finally:
        pyplot = sys.modules.get("matplotlib.pyplot")
        if pyplot is not None:
            pyplot.close(figure)
    return write_atomic(path, buffer.getvalue())
