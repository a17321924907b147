"""Old names kept for one release: using one warns (DeprecationWarning) and names the new one."""

from __future__ import annotations

import importlib
import warnings
from collections.abc import Callable, Mapping

#: The release in which the old names go.
REMOVED_IN = "0.3"


def warn_moved(old: str, new: str, *, stacklevel: int = 3) -> None:
    """Warn that ``old`` is now ``new`` (both dotted paths)."""
    warnings.warn(f"{old} is now {new}; the old name goes in lcp-control {REMOVED_IN}",
                  DeprecationWarning, stacklevel=stacklevel)


def renamed_attributes(module: str, renamed: Mapping[str, str],
                       modules: Mapping[str, str] | None = None) -> Callable[[str], object]:
    """A module ``__getattr__`` serving the old names of ``module``.

    ``renamed`` maps an old attribute name to the new one's dotted path
    (``"lcp_control.control.legendre:LegendreRobustLaw"``); reading the old name warns and
    returns the new object. ``modules`` maps old submodule paths to new ones: reading
    ``module.<old submodule>`` warns and gives the new module.
    """

    def __getattr__(name: str) -> object:
        if modules and f"{module}.{name}" in modules:
            new = modules[f"{module}.{name}"]
            warn_moved(f"{module}.{name}", new)
            return importlib.import_module(new)
        target = renamed.get(name)
        if target is None:
            raise AttributeError(f"module {module!r} has no attribute {name!r}")
        where, _, attribute = target.partition(":")
        warn_moved(f"{module}.{name}", f"{where}.{attribute}")
        return getattr(importlib.import_module(where), attribute)

    return __getattr__
