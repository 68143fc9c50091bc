"""Design map: the peg-in-hole verdict over clearance × μ × compliance-centre height × depth.

Over a million configurations of the paper's peg-in-hole (``jampin.scenes.peg_in_hole``,
hole width D = 1 m, a lateral force ``force_x`` = -1 N and a moment of 1 N·m at the compliance
centre), analysed in chunks on jampin's process pool (``jampin.plan.executor.map_chunks``): each chunk is
one (clearance, height) pair and a block of μ values, at every insertion depth; the chunk
rebuilds its scenes in the worker and sends back the verdict codes, which are streamed into
a ``.npy`` file in order. The same map is computed on 1 and on 2 worker processes, checked
identical, and drawn as docs/images/peg_in_hole_design_map.png.

    python benchmarks/design_map.py [--out DIR] [--quick]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

import jampin  # noqa: E402
from jampin.scenes import peg_in_hole  # noqa: E402
from jampin.scenes.peg_in_hole import START_GAP, PegGeometry  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
HOLE = 1.0  # D [m]
LENGTH = 2.0  # peg length [m]: the deepest insertion
FORCE_X, MOMENT = -1.0, 1.0  # [N], [N·m] at the compliance centre
CLEARANCES = (0.005, 0.02, 0.08)  # (D - d) / D
HEIGHTS = (0.0, 0.5, 1.0, 2.0)  # compliance centre above the centre of the peg's bottom face, in D
MUS = np.linspace(0.02, 1.0, 80)
DEPTHS = 1100  # samples of the insertion depth per (clearance, height, μ)
MU_BLOCK = 8  # μ values per chunk
COLOURS = {"impossible": "#2a9d8f", "possible": "#e76f51", "undetermined": "#e9c46a",
           "not-stable": "#adb5bd"}


def depths(clearance: float, samples: int = DEPTHS) -> np.ndarray:
    """Insertion depths l [m] of the two-point contact, from its start to the peg's length."""
    geometry = PegGeometry(HOLE * (1.0 - clearance), HOLE, 0.0, LENGTH)
    return np.linspace(geometry.depth((1.0 - START_GAP) * geometry.start_tilt), LENGTH, samples)


def verdict_block(chunk: tuple[float, float, tuple[float, ...], int]) -> np.ndarray:
    """Verdict codes (index into ``tuple(jampin.Verdict)``), shape (len(mus), samples)."""
    clearance, height, mus, samples = chunk
    width = HOLE * (1.0 - clearance)
    geometry = PegGeometry(width, HOLE, height, LENGTH)
    tilts = np.array([geometry.tilt_at_depth(depth) for depth in depths(clearance, samples)])
    codes = np.empty((len(mus), samples), dtype=np.int8)
    for row, mu in enumerate(mus):
        scene = peg_in_hole(d=width, D=HOLE, compliance_height=height, mu=mu,
                            force_x=FORCE_X, moment=MOMENT, length=LENGTH)
        codes[row] = scene.analyze_batch(tilts).verdict
    return codes


def chunks(mus: np.ndarray, samples: int) -> list[tuple[float, float, tuple[float, ...], int]]:
    """The work: (clearance, height, block of μ, depth samples), in map order."""
    return [
        (clearance, height, tuple(float(m) for m in mus[first : first + MU_BLOCK]), samples)
        for clearance in CLEARANCES
        for height in HEIGHTS
        for first in range(0, len(mus), MU_BLOCK)
    ]


def run(workers: int, mus: np.ndarray, samples: int, path: Path) -> tuple[np.ndarray, float]:
    """The map on ``workers`` processes, streamed into ``path``; and its wall time [s]."""
    work = chunks(mus, samples)
    shape = (len(CLEARANCES), len(HEIGHTS), len(mus), samples)
    codes = np.lib.format.open_memmap(path, mode="w+", dtype=np.int8, shape=shape)
    flat = codes.reshape(len(CLEARANCES) * len(HEIGHTS), len(mus), samples)
    start = time.perf_counter()
    with jampin.ProcessPool(workers) as pool:
        sizes = [len(c[2]) * samples for c in work]
        for index, block in enumerate(jampin.plan.executor.map_chunks(pool, verdict_block, work, sizes=sizes,
                                                        label=f"{workers} worker(s)")):
            panel, first = divmod(index, -(-len(mus) // MU_BLOCK))
            flat[panel, first * MU_BLOCK : first * MU_BLOCK + len(block)] = block
            codes.flush()
    return codes, time.perf_counter() - start


def draw(codes: np.ndarray, mus: np.ndarray, samples: int, times: dict[str, float], path: Path) -> None:
    verdicts = [v.value for v in jampin.Verdict]
    colours = ListedColormap([COLOURS[v] for v in verdicts])
    figure, axes = plt.subplots(len(CLEARANCES), len(HEIGHTS), figsize=(13, 8.6),
                                sharex=True, sharey=True, constrained_layout=True)
    for i, clearance in enumerate(CLEARANCES):
        along = depths(clearance, samples) / HOLE
        for j, height in enumerate(HEIGHTS):
            ax = axes[i, j]
            ax.axvspan(0.0, along[0], facecolor="white", hatch="////", edgecolor="#cccccc", lw=0)
            ax.imshow(codes[i, j], origin="lower", aspect="auto", cmap=colours, vmin=-0.5,
                      vmax=len(verdicts) - 0.5, interpolation="nearest",
                      extent=(along[0], along[-1], mus[0], mus[-1]))
            ax.set_xlim(0.0, LENGTH / HOLE)
            if i == 0:
                ax.set_title(f"compliance centre h = {height:g} D", fontsize=11)
            if j == 0:
                ax.set_ylabel(f"clearance {100 * clearance:g} %\n\nfriction μ", fontsize=10)
            if i == len(CLEARANCES) - 1:
                ax.set_xlabel("insertion depth l / D")
    count = codes.size
    handles = [Patch(color=COLOURS[v], label=v) for v in verdicts]
    handles.append(Patch(facecolor="white", hatch="////", edgecolor="#cccccc", label="no two-point contact"))
    figure.legend(handles=handles, loc="outside lower center", ncol=5, frameon=False)
    figure.suptitle(
        f"Peg-in-hole: can the peg jam? {count:,} configurations (lateral force {FORCE_X:g} N, "
        f"moment {MOMENT:g} N·m at the compliance centre) — "
        + ", ".join(f"{k}: {v:.1f} s" for k, v in times.items()),
        fontsize=11,
    )
    figure.savefig(path, dpi=110)
    plt.close(figure)


def main() -> None:
    options = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    options.add_argument("--out", type=Path, default=Path("design-map-output"))
    options.add_argument("--quick", action="store_true", help="a small map (for a smoke run)")
    args = options.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    mus, samples = (MUS[::10], 50) if args.quick else (MUS, DEPTHS)
    times, maps = {}, {}
    for workers in (1, 2):
        maps[workers], seconds = run(workers, mus, samples, args.out / f"verdicts_{workers}.npy")
        times[f"{workers} worker{'s' if workers > 1 else ''}"] = seconds
        print(f"{workers} worker(s): {maps[workers].size} configurations in {seconds:.1f} s "
              f"({maps[workers].size / seconds:,.0f} per second)")
    assert np.array_equal(maps[1], maps[2]), "the map differs between 1 and 2 workers"
    counts = {v.value: int((maps[1] == k).sum()) for k, v in enumerate(jampin.Verdict)}
    picture = args.out / "peg_in_hole_design_map.png" if args.quick else (
        ROOT / "docs" / "images" / "peg_in_hole_design_map.png")
    draw(np.asarray(maps[1]), mus, samples, times, picture)
    summary = {"configurations": int(maps[1].size), "seconds": times, "verdicts": counts}
    (args.out / "design_map.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(json.dumps(summary, indent=1))
    print(f"wrote {picture}")


if __name__ == "__main__":
    main()
