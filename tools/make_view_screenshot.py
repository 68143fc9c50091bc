"""Write ``docs/images/view.png``: the browser view of a bundled scene, as headless Chromium shows it.

Serves the scene with :func:`jampin.view`, opens it in Debian's Chromium
(``/usr/bin/chromium``, software WebGL) through playwright, closes the
software-rendering notice, moves the slider to ``--at`` (a position number),
and saves a palette PNG. Needs ``pip install '.[test]'`` and Chromium.
Run: ``python tools/make_view_screenshot.py [SCENE] [--at N] [--contacts]``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from PIL import Image

import jampin

FLAGS = [
    "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
]


def main() -> None:
    arguments = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    arguments.add_argument("scene", nargs="?", default="ur5_forearm_push")
    arguments.add_argument("--at", type=int, default=-1, help="slider position (default: the last)")
    arguments.add_argument("--contacts", action="store_true", help="look at the contacts")
    arguments.add_argument("--out", default=str(Path(__file__).parents[1] / "docs/images/view.png"))
    args = arguments.parse_args()
    from playwright.sync_api import sync_playwright

    viewer = jampin.view(args.scene, port=0)
    try:
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(executable_path="/usr/bin/chromium", args=FLAGS)
            page = browser.new_page(viewport={"width": 1280, "height": 720})
            page.goto(viewer.url)
            page.wait_for_selector("canvas")
            time.sleep(3.0)
            notice = page.get_by_text("Software WebGL rendering detected")
            if notice.count():
                notice.locator("xpath=../..").locator("button").first.click()
            viewer.show(args.at % len(viewer.frames))
            if args.contacts:
                page.get_by_role("button", name="the contacts").click()
            time.sleep(3.0)
            page.screenshot(path=args.out)
            browser.close()
    finally:
        viewer.close()
    Image.open(args.out).convert("RGB").quantize(colors=256).save(args.out, optimize=True)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
