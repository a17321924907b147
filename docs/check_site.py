"""Check the links of a built documentation site, offline.

    python docs/check_site.py docs/_build/html

Reads every HTML file of the site and checks each ``href``, ``src`` and ``srcset`` in it:

* a relative address must name a file of the site, and its ``#fragment`` (if any) an element
  ``id`` (or an ``<a name>``) of that file; a bare ``#fragment`` one of the same page;
* an absolute address (``https://…``) is allowed only as a link a reader follows (``<a href>``):
  a resource the page itself loads (a script, stylesheet, image, font, frame) from outside the
  site would fail offline, so it is an error.

Prints one line per broken address (the page, the address and why), then a count, and exits
with 1 when any address is broken. The files under ``_static/`` are the theme's and the tools'
assets and are not read; their own addresses are checked where a page uses them.
Standard library only.
"""

from __future__ import annotations

import argparse
import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

#: The attributes that hold an address, and whether the page loads it itself.
ADDRESSES = {"href": False, "src": True, "srcset": True, "data": True, "poster": True}
#: Tags whose ``href`` the page loads itself (a stylesheet, an icon, a preloaded font).
LOADED_HREF = {"link"}


class _Page(HTMLParser):
    """The addresses and the anchors of one HTML page."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.anchors: set[str] = set()
        self.addresses: list[tuple[str, str, bool]] = []  # (tag, address, loaded by the page)

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        values = dict(attrs)
        for key in ("id", "name") if tag == "a" else ("id",):
            if values.get(key):
                self.anchors.add(values[key])
        rel = (values.get("rel") or "").split()
        for attribute, loaded in ADDRESSES.items():
            value = values.get(attribute)
            if not value:
                continue
            if tag == "link" and attribute == "href" and rel and set(rel) <= {
                    "canonical", "alternate", "index", "search", "next", "prev", "author",
                    "license", "help", "top", "up", "copyright"}:
                loaded_here = False  # a link to a page, not a resource of this one
            else:
                loaded_here = loaded or (attribute == "href" and tag in LOADED_HREF)
            if attribute == "srcset":
                for candidate in value.split(","):
                    if candidate.strip():
                        self.addresses.append((tag, candidate.split()[0], loaded_here))
            else:
                self.addresses.append((tag, value, loaded_here))


def _read(path: Path) -> _Page:
    page = _Page()
    page.feed(path.read_text(encoding="utf-8", errors="replace"))
    page.close()
    return page


def broken_addresses(site: Path) -> tuple[list[str], int]:
    """(one line per broken address, the number of addresses checked) of the site ``site``."""
    site = site.resolve()
    pages = sorted(p for p in site.rglob("*.html") if "_static" not in p.relative_to(site).parts)
    if not pages:
        return [f"{site}: no HTML page (expected the output folder of an html build)"], 0
    parsed: dict[Path, _Page] = {}

    def page_of(path: Path) -> _Page:
        if path not in parsed:
            parsed[path] = _read(path)
        return parsed[path]

    broken, checked = [], 0
    for path in pages:
        where = path.relative_to(site)
        for tag, address, loaded in page_of(path).addresses:
            checked += 1
            parts = urlsplit(address)
            if parts.scheme in ("mailto", "tel", "javascript", "data"):
                continue
            if parts.scheme or parts.netloc:
                if loaded:
                    broken.append(f"{where}: <{tag}> loads {address} from outside the site "
                                  "(fails offline)")
                continue
            target = path if not parts.path else (path.parent / unquote(parts.path)).resolve()
            if target.is_dir():
                target = target / "index.html"
            if site not in target.parents and target != site:
                broken.append(f"{where}: {address} points outside the site")
                continue
            if not target.is_file():
                broken.append(f"{where}: {address}: no file {target.relative_to(site)}")
                continue
            fragment = unquote(parts.fragment)
            if fragment and target.suffix == ".html" and fragment not in page_of(target).anchors:
                broken.append(f"{where}: {address}: {target.relative_to(site)} has no anchor "
                              f"#{fragment}")
    return broken, checked


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("site", type=Path, help="the output folder of the html build")
    args = parser.parse_args(argv)
    if not args.site.is_dir():
        parser.error(f"{args.site}: no such folder (build the site first)")
    broken, checked = broken_addresses(args.site)
    for line in broken:
        print(line)
    print(f"check_site: {checked} addresses checked, {len(broken)} broken")
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main())
