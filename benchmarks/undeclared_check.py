"""Cost of checking the undeclared collision pairs (GeometryContacts(check_undeclared=...)).

Runs the panda_push analysis (129 undeclared pairs: the Panda's link meshes, the
finger boxes, the box and the table) with the check on and off, interleaved,
and prints the median CPU time per analysis and their ratio.

    python benchmarks/undeclared_check.py
"""

from __future__ import annotations

import time

import numpy as np

import jampin.geometry.geometry_contacts as geometry
from jampin.scenes.panda_push import panda_push


def scene_without_check():
    """panda_push with ``check_undeclared=False`` in its GeometryContacts."""
    original = geometry.GeometryContacts.__init__

    def without_check(self, *args, **options):
        options.setdefault("check_undeclared", False)
        original(self, *args, **options)

    geometry.GeometryContacts.__init__ = without_check
    try:
        return panda_push()
    finally:
        geometry.GeometryContacts.__init__ = original


def main(repeats: int = 400) -> None:
    scenes = {"on": panda_push(), "off": scene_without_check()}
    point = scenes["on"].plan(0.0)
    times: dict[str, list[float]] = {"on": [], "off": []}
    for k in range(repeats + 20):  # interleaved, so both see the same machine load
        for name, scene in scenes.items():
            start = time.thread_time()  # CPU time of this thread: robust to a shared machine
            scene.analyzer.analyze(point.q, point.v_plan, point.tau, point.jammed)
            if k >= 20:
                times[name].append(time.thread_time() - start)
    on, off = (float(np.median(times[n])) * 1e6 for n in ("on", "off"))
    print(f"panda_push analyze (median CPU time of {repeats}, interleaved): check on {on:.0f} us, "
          f"off {off:.0f} us, ratio {on / off:.2f}")


if __name__ == "__main__":
    main()
