"""Every name ``lcp_control`` exports is in the API reference, and nothing else is.

The pages of ``docs/api/`` list the public face by subject in ``autosummary`` tables. At the
start of a build this reads those tables and compares them with ``lcp_control.__all__``: a
name exported but not listed, listed but not exported, or listed twice is a warning naming it
(an error under ``-W``), so the reference cannot fall behind the package.
"""

from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

from sphinx.application import Sphinx
from sphinx.util import logging

logger = logging.getLogger(__name__)

#: One entry of an autosummary table: an indented name after the directive's options.
ENTRY = re.compile(r"^\s+(?:~?lcp_control\.)?(?P<name>[A-Za-z_][A-Za-z0-9_]*)\s*$")


def listed_names(page: Path) -> list[str]:
    """The names in the autosummary tables of one reST page."""
    names, inside = [], False
    for line in page.read_text(encoding="utf-8").splitlines():
        if line.startswith(".. autosummary::"):
            inside = True
            continue
        if inside:
            if line.strip() == "" or line.lstrip().startswith(":"):
                continue
            match = ENTRY.match(line)
            if match is None:
                inside = False
                continue
            names.append(match["name"])
    return names


def check_api_coverage(app: Sphinx) -> None:
    import lcp_control

    listed = Counter()
    for page in sorted((Path(app.srcdir) / "api").glob("*.rst")):
        listed.update(listed_names(page))
    exported = set(lcp_control.__all__)
    for name in sorted(exported - set(listed)):
        logger.warning("lcp_control.%s is exported but not in the API reference (docs/api/)",
                       name, type="lcp", subtype="api_coverage")
    for name in sorted(set(listed) - exported):
        logger.warning("docs/api/ lists %s, which lcp_control.__all__ does not export", name,
                       type="lcp", subtype="api_coverage")
    for name, count in sorted(listed.items()):
        if count > 1:
            logger.warning("docs/api/ lists %s %d times", name, count, type="lcp",
                           subtype="api_coverage")


def setup(app: Sphinx) -> dict:
    app.connect("builder-inited", check_api_coverage)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
