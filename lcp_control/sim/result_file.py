"""A result file: named arrays with their units and JSON documents, in one HDF5 file.

Layout (format :data:`FORMAT`, version :data:`FORMAT_VERSION`)::

    /                    attributes: format, format_version, scalars (numbers, text),
                         and each document as JSON text (``document:<name>``)
    /<name>              one dataset per array, attribute ``unit`` (a text, or one text per
                         column), ``description``
    /<group>/<name>      a mapping of arrays (a run's ``measured`` signals) as a group

An array that is None is listed in the root attribute ``absent`` (JSON), so None and an empty
array stay apart.

Why HDF5 (h5py) and not netCDF: a run's arrays have shapes of their own (N × nq, N × m with
m = 0 for a law without state, the controller's samples on a time axis of their own, a
mapping of measured signals that holds only those a law declared) and its metadata is ragged
(nested parameter dictionaries, a free provenance mapping). HDF5 stores each as it is; netCDF as
xarray writes it lays every array on named shared dimensions and keeps attributes to flat
numbers and text, so the file would need a naming scheme of its own for the same content.
HDF5 files are read by MATLAB (``h5read``, ``h5readatt``), Julia (HDF5.jl), Python (h5py;
``pandas.read_hdf`` reads only PyTables' own layout, so a pandas user reads the arrays with
h5py or calls :meth:`~lcp_control.sim.result.SimulationResult.to_dataframe` on a loaded result)
and the HDF5 command-line tools (``h5dump``). The netCDF-4 library opens many plain HDF5 files,
but this layout makes no promise to it.

The file is built in memory and written by :func:`lcp_control.core.files.write_atomic`, so a reader
sees either the old file or the whole new one.
"""

from __future__ import annotations

import io
import json
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lcp_control.core.exceptions import ResultFileError
from lcp_control.core.files import write_atomic

#: The ``format`` attribute of every result file.
FORMAT = "lcp-control simulation result"
#: The layout version written; files of a higher version are refused on reading.
FORMAT_VERSION = 1
_DOCUMENT = "document:"


@dataclass
class ResultFile:
    """The content of a result file: arrays (a mapping for a group), their units, scalars
    (float, int, text) and documents (anything JSON holds)."""

    arrays: dict[str, np.ndarray | dict[str, np.ndarray] | None] = field(default_factory=dict)
    units: dict[str, str | list[str]] = field(default_factory=dict)
    descriptions: dict[str, str] = field(default_factory=dict)
    scalars: dict[str, float | int | str] = field(default_factory=dict)
    documents: dict[str, object] = field(default_factory=dict)
    format_version: int = FORMAT_VERSION


def write(path: str | os.PathLike[str], content: ResultFile) -> Path:
    """Write ``content`` as an HDF5 result file at ``path`` (atomically); return the path.

    Raises:
        ResultFileError: an array without a unit, or a document JSON cannot hold.
    """
    import h5py

    buffer = io.BytesIO()
    with h5py.File(buffer, "w", track_order=True) as handle:  # mappings keep their order
        handle.attrs["format"] = FORMAT
        handle.attrs["format_version"] = FORMAT_VERSION
        absent = sorted(name for name, value in content.arrays.items() if value is None)
        handle.attrs["absent"] = json.dumps(absent)
        for name, value in content.scalars.items():
            handle.attrs[name] = value
        for name, document in content.documents.items():
            try:
                handle.attrs[_DOCUMENT + name] = json.dumps(document, allow_nan=True)
            except TypeError as error:
                raise ResultFileError(f"{path}: document {name!r} cannot be written as JSON "
                                      f"({error})") from None
        for name, value in content.arrays.items():
            if value is None:
                continue
            if isinstance(value, Mapping):
                group = handle.create_group(name, track_order=True)
                for key, array in value.items():
                    _dataset(group, key, array, content, f"{name}/{key}", path)
            else:
                _dataset(handle, name, value, content, name, path)
    return write_atomic(path, buffer.getvalue())


def _dataset(parent, name: str, array: np.ndarray, content: ResultFile, key: str,
             path) -> None:
    unit = content.units.get(key, content.units.get(key.split("/")[0]))
    if unit is None:
        raise ResultFileError(f"{path}: array {key!r} has no unit")
    dataset = parent.create_dataset(name, data=np.asarray(array))
    dataset.attrs["unit"] = unit
    if key in content.descriptions:
        dataset.attrs["description"] = content.descriptions[key]


def read(path: str | os.PathLike[str]) -> ResultFile:
    """The content of the result file at ``path``, arrays in their stored dtype and shape.

    Raises:
        ResultFileError: (one line naming the file) it does not exist, is not HDF5, is
            truncated or damaged, is HDF5 of something else, or has a newer format version.
    """
    import h5py

    path = Path(path)
    if not path.is_file():
        raise ResultFileError(f"{path}: no such result file")
    try:
        if not h5py.is_hdf5(path):
            raise ResultFileError(f"{path}: not an HDF5 file (expected a result written by "
                                  f"SimulationResult.save)")
        with h5py.File(path, "r") as handle:
            return _content(handle, path)
    except ResultFileError:
        raise
    except (OSError, KeyError, ValueError, TypeError) as error:
        first = str(error).strip().splitlines()[0] if str(error).strip() else ""
        raise ResultFileError(f"{path}: truncated or damaged result file "
                              f"({type(error).__name__}: {first})") from None


def _content(handle, path: Path) -> ResultFile:
    import h5py

    attrs = handle.attrs
    kind = attrs.get("format")
    if kind != FORMAT:
        raise ResultFileError(f"{path}: an HDF5 file, but not an lcp-control result (its "
                              f"'format' attribute is {kind!r}, expected {FORMAT!r})")
    version = int(attrs["format_version"])
    if version > FORMAT_VERSION:
        raise ResultFileError(f"{path}: result format version {version} is newer than this "
                              f"lcp-control reads ({FORMAT_VERSION}): upgrade lcp-control")
    content = ResultFile(format_version=version)
    for name in json.loads(attrs["absent"]):
        content.arrays[name] = None
    for name, value in attrs.items():
        if name in ("format", "format_version", "absent"):
            continue
        if name.startswith(_DOCUMENT):
            content.documents[name[len(_DOCUMENT):]] = json.loads(value)
        else:
            content.scalars[name] = _scalar(value)
    for name, item in handle.items():
        if isinstance(item, h5py.Group):
            content.arrays[name] = {key: item[key][()] for key in item}
            for key in item:
                _units_of(item[key], f"{name}/{key}", content)
        else:
            content.arrays[name] = item[()]
            _units_of(item, name, content)
    return content


def _units_of(dataset, key: str, content: ResultFile) -> None:
    unit = dataset.attrs.get("unit")
    content.units[key] = [str(u) for u in unit] if isinstance(unit, np.ndarray) else str(unit)
    if "description" in dataset.attrs:
        content.descriptions[key] = str(dataset.attrs["description"])


def _scalar(value) -> float | int | str:
    """An attribute as the Python value it was written from (bit-identical numbers)."""
    if isinstance(value, bytes):
        return value.decode("utf-8")
    if isinstance(value, np.floating):
        return float(value)
    if isinstance(value, np.integer | np.bool_):
        return value.item()
    return value

