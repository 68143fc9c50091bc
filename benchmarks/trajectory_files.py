"""Time and peak memory of reading a 10⁶-row trajectory file (CSV and NPZ), beside the file size.

Each read runs in a fresh process whose peak RSS is reset after the imports (Linux:
``/proc/self/clear_refs``), so the peak is the read's own; the RSS before it is subtracted. Run: ``python benchmarks/trajectory_files.py [ROWS]``.
"""

from __future__ import annotations

import math
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROWS = 1_000_000
CHILD = """
import sys, time
from jampin.files.trajectory_files import read_trajectory
from jampin.scenes import block_in_palm
def status(key):  # [bytes]
    return next(int(l.split()[1]) * 1024 for l in open("/proc/self/status") if l.startswith(key))
model = block_in_palm().analyzer.model
open("/proc/self/clear_refs", "w").write("5")  # VmHWM (peak RSS) := VmRSS
base = status("VmRSS:")
start = time.perf_counter()
times, q = read_trajectory(sys.argv[1], model)
elapsed = time.perf_counter() - start
print(elapsed, status("VmHWM:") - base, len(times))
"""


def write_push(path: Path, rows: int) -> Path:
    """A block-in-palm push of ``rows`` samples, written by :func:`write_trajectory`."""
    from jampin.files.trajectory_files import write_trajectory
    from jampin.scenes import block_in_palm

    t = np.linspace(0.0, 1.0, rows)
    x = 0.3 + 0.7 * t
    q = np.column_stack([x, np.zeros(rows), np.ones(rows), np.zeros(rows), np.arctan2(1.0, x)])
    return write_trajectory(path, block_in_palm().analyzer.model, t, q)


def measure(path: Path) -> tuple[float, float, int]:
    """Seconds and peak RSS [bytes] of reading ``path`` in a fresh process, and the samples read."""
    out = subprocess.run([sys.executable, "-c", CHILD, str(path)], capture_output=True, text=True, check=True)
    seconds, peak, samples = out.stdout.split()
    return float(seconds), float(peak), int(samples)


def main() -> None:
    rows = int(sys.argv[1]) if len(sys.argv) > 1 else ROWS
    with tempfile.TemporaryDirectory() as folder:
        print(f"{'file':>6} {'rows':>9} {'size [MB]':>10} {'read [s]':>9} {'peak RSS [MB]':>14} {'RSS / size':>11}")
        for suffix in (".csv", ".npz"):
            path = write_push(Path(folder) / f"push{suffix}", rows)
            size = path.stat().st_size
            seconds, peak, samples = measure(path)
            assert samples == rows
            ratio = peak / size if size else math.nan
            print(f"{suffix:>6} {rows:>9} {size / 1e6:>10.1f} {seconds:>9.2f} {peak / 1e6:>14.1f} {ratio:>11.2f}")


if __name__ == "__main__":
    main()
