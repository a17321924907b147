"""The built documentation site in headless Chromium, offline.

Runs on a site already built (``python -m sphinx -T -W --keep-going -b html docs
docs/_build/html``) whose folder ``LCP_DOCS_HTML`` names; without it the tests skip.
``LCP_DOCS_PAGES`` (paths relative to the site, separated by spaces) chooses the pages; the
default is :data:`PAGES`.
Each page is opened from its file and must show every image (``naturalWidth > 0``), typeset its
math with the MathJax copy of the site, and raise no console error or uncaught exception, with
no failed request and no request leaving the site.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from browser import Browser, require_chromium  # tests/browser.py

pytestmark = [pytest.mark.browser, pytest.mark.docs]

#: The landing page, a tutorial, the gallery, one gallery example and one API page.
PAGES = ("index.html", "tutorials/urdf-arm.html", "gallery/index.html",
         "gallery/long_run.html", "api/generated/lcp_control.Experiment.html")


def _pages() -> tuple[str, ...]:
    given = os.environ.get("LCP_DOCS_PAGES", "").split()
    return tuple(given) or PAGES


@pytest.fixture(scope="module")
def site() -> Path:
    folder = os.environ.get("LCP_DOCS_HTML")
    if not folder:
        pytest.skip("LCP_DOCS_HTML is not set: build the site and set it to the html folder")
    site = Path(folder)
    if not (site / "index.html").is_file():
        pytest.fail(f"LCP_DOCS_HTML={folder}: no index.html there (build the site first)",
                    pytrace=False)
    return site


# every image of the page, with whether it loaded
IMAGES = ("Array.from(document.images).map(i => "
          "({src: i.currentSrc || i.src, loaded: i.complete && i.naturalWidth > 0}))")
# the number of formulas MathJax typeset, once it has; -1 on a page without MathJax, -2 when
# MathJax was configured but did not start within 10 s
MATH = ("(async () => { if (!window.MathJax) return -1;"
        " const started = () => MathJax.startup && MathJax.startup.promise;"
        " for (let k = 0; k < 200 && !started(); k++)"
        "   await new Promise(r => setTimeout(r, 50));"
        " if (!started()) return -2;"
        " await MathJax.startup.promise;"
        " return document.querySelectorAll('mjx-container').length; })()")


@pytest.mark.parametrize("page", _pages())
def test_page_shows_everything_offline(site, page):
    path = site / page
    assert path.is_file(), f"{page}: not in the built site {site}"
    with Browser(require_chromium(), width=1200, height=900) as browser:
        browser.open(path)
        browser.wait_for("document.readyState === 'complete'")
        formulas = browser.evaluate(MATH)
        browser.pump(0.5)  # late requests (fonts MathJax asked for)
        images = browser.evaluate(IMAGES)
        events = browser.events
        errors = browser.errors()
        requests = browser.requests()
    not_shown = [image["src"] for image in images if not image["loaded"]]
    assert not not_shown, f"{page}: images not shown: {not_shown}"
    urls = {e["params"]["requestId"]: e["params"]["request"]["url"] for e in events
            if e.get("method") == "Network.requestWillBeSent"}
    failed = [f"{urls.get(e['params']['requestId'], '?')}: {e['params'].get('errorText')}"
              for e in events if e.get("method") == "Network.loadingFailed"]
    assert not failed, f"{page}: failed requests: {failed}"
    outside = [url for url in requests if not url.startswith(("file://", "data:", "blob:"))]
    assert not outside, f"{page}: requests leaving the site: {outside}"
    assert not errors, f"{page}: console errors or exceptions: {errors}"
    # a page with math (Sphinx marks it class="math") typesets it with the site's own MathJax
    if 'class="math' in path.read_text(encoding="utf-8"):
        assert formulas > 0, f"{page}: has math, but MathJax typeset none ({formulas})"
        assert any("/_static/mathjax/" in url for url in requests), requests
    if page.startswith("gallery/") and page != "gallery/index.html":
        assert any("/_images/sphx_glr_" in image["src"] for image in images), (
            f"{page}: no figure of the example's run")
