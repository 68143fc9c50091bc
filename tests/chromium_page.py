"""Headless Chromium for the browser view's tests, and waiting on a condition.

Debian's ``chromium`` (``/usr/bin/chromium``, installed by ``.ci/run``) driven by
playwright's Python client; without it the tests fail and say so, they never skip.
"""

from __future__ import annotations

import os
import shutil
import time
from collections.abc import Callable, Iterator

import pytest

CHROMIUM_FLAGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    # WebGL without a GPU: ANGLE on SwiftShader (without these the canvas stays blank).
    "--use-gl=angle",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
]
VIEWPORT = {"width": 1000, "height": 700}


def launch_chromium() -> Iterator:
    """A playwright ``Browser`` on Debian's Chromium (a generator, for a fixture)."""
    executable = shutil.which("chromium") or "/usr/bin/chromium"
    if not os.path.isfile(executable):
        pytest.fail(
            "the browser view tests need Chromium at /usr/bin/chromium: "
            "apt-get install -y chromium chromium-driver (.ci/run does this)",
            pytrace=False,
        )
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=executable, args=CHROMIUM_FLAGS)
        yield browser
        browser.close()


def wait_for(condition: Callable[[], object], timeout: float, what: str):
    """Poll ``condition()`` until it returns something other than None or False; fail naming
    ``what`` after ``timeout`` s."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = condition()
        if value is not None and value is not False:
            return value
        time.sleep(0.2)
    pytest.fail(f"timed out after {timeout:g} s waiting for {what}")
