"""Fixtures for the live view's tests: a real headless Chromium driven by playwright, and trials
run by `proactive` in their own process from a folder outside the checkout.

Browser tests skip, with the reason, when Debian's `chromium` is not on PATH (`.ci/run` installs
it) or playwright is not installed. The browser resolves no host name and goes nowhere but the
loopback address the test gives it; every request a page makes elsewhere is counted (and fails).
Screenshots go to $PROACTIVE_TEST_ARTIFACTS when it is set, else beside the test's tmp_path.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TRIALS = ROOT / "specs" / "trials"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
# Chromium's own traffic off (updates, metrics, sync, safe browsing) and no name resolved: a page
# that reached for anything but the server under test would fail visibly.
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
                 "--disable-sync", "--disable-domain-reliability", "--no-first-run", "--no-pings",
                 "--disable-features=Translate,OptimizationHints,MediaRouter,AutofillServerCommunication",
                 "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1"]


@pytest.fixture(scope="module")  # not the session's: playwright's event loop runs in this thread while it lives,
def browser():                  # and asyncio.run (Dask's client) refuses to start beside it in a later test
    if CHROMIUM is None:
        pytest.skip("no chromium on PATH (Debian: apt-get install chromium; .ci/run installs it)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.skip("playwright is not installed (pip install -e '.[test]')")
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        try:
            yield b
        finally:
            b.close()


@pytest.fixture
def page(browser):
    """A fresh page; `.elsewhere` lists every request it made to anything but 127.0.0.1 (the browser
    resolves no name, so such a request also fails)."""
    context = browser.new_context(viewport={"width": 1400, "height": 1100})
    page = context.new_page()
    page.elsewhere = []
    page.errors = []
    page.on("request", lambda r: None if re.match(r"^http://127\.0\.0\.1:\d+/", r.url) else page.elsewhere.append(r.url))
    page.on("pageerror", lambda e: page.errors.append(str(e)))
    try:
        yield page
    finally:
        context.close()


@pytest.fixture
def artifacts(tmp_path) -> Path:
    folder = Path(os.environ.get("PROACTIVE_TEST_ARTIFACTS") or tmp_path / "artifacts")
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def proactive(*args, cwd, **kw) -> subprocess.Popen:
    """`proactive ARGS` in its own process (python -m proactive_hri), from `cwd`."""
    return subprocess.Popen([sys.executable, "-m", "proactive_hri", *map(str, args)], cwd=cwd, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, **kw)


def url_from(stream, what: str = "live view: ") -> str:
    """The page's address from the line the command prints first on `stream`."""
    line = stream.readline()
    match = re.search(r"http://127\.0\.0\.1:\d+/", line)
    assert line.startswith(what) and match, line
    return match.group(0)
