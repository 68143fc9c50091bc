"""Where ``jampin sweep`` spends its time: wall and CPU seconds per stage, per sample.

    python benchmarks/sweep_stages.py 100000            # this checkout
    PYTHONPATH=/path/to/other/checkout python benchmarks/sweep_stages.py 100000

Runs ``jampin sweep block_in_palm --param x=0.05:1.5:N --out DIR`` in this
process with timers around its stages (those the checkout has): building the
plan points, ``analyze_batch``, the chunk's arrays, the CSV, the boundary
search, the report. Times are inclusive (the boundary search analyses its own
midpoints); ``total`` is the whole command after imports. The last line is
the total without ``analyze_batch``. Peak RSS is that of the whole process.

CPU seconds are the command's own thread's (``time.thread_time``): the CSV rows are
formatted and written by a thread of their own meanwhile (:class:`jampin.files.sweep_csv.SweepTable`),
whose CPU would otherwise land in whichever stage runs; it is the line ``beside: other
threads`` (the process's CPU minus the command thread's).
"""

from __future__ import annotations

import argparse
import importlib
import resource
import sys
import tempfile
import time
from collections import defaultdict

STAGES = {
    "plan points": [("jampin.files.scene_batch", "SceneFileBatch.points"),
                    ("jampin.files.scene_batch", "SceneFileBatch.plan_batch")],
    "analyze_batch": [("jampin.analysis.analyzer", "JamAnalyzer.analyze_batch")],
    "chunk arrays": [("jampin.plan.recipes", "part_of_batch"),
                     ("jampin.files.scene_file_sweep", "part_of_batch"),
                     ("jampin.files.scene_file_sweep", "brief_failures")],
    "sweep (all chunks)": [("jampin.cli.commands", "run_sweep"), ("jampin.cli.output", "stream_sweep")],
    "CSV": [("jampin.cli.commands", "write_sweep_csv"), ("jampin.files.sweep_csv", "SweepTable.add")],
    "boundary scan": [("jampin.plan.boundary_scan", "SampleScan.add")],
    "verdict runs": [("jampin.plan.sweep_stream", "SweepSummary.add")],
    "boundary search": [("jampin.cli.commands", "boundary_search"), ("jampin.cli.output", "boundary_search")],
    "report": [("jampin.cli.commands", "sweep_report")],
    "picture": [("jampin.cli.commands", "write_sweep_picture")],
    "manifest": [("jampin.cli.manifest", "OutputRun.write")],
}
WALL: dict[str, float] = defaultdict(float)
CPU: dict[str, float] = defaultdict(float)


def timer(stage: str, function):
    depth = [0]

    def timed(*args, **kwargs):
        if depth[0]:
            return function(*args, **kwargs)
        depth[0] += 1
        wall, cpu = time.perf_counter(), time.thread_time()
        try:
            return function(*args, **kwargs)
        finally:
            WALL[stage] += time.perf_counter() - wall
            CPU[stage] += time.thread_time() - cpu
            depth[0] -= 1

    return timed


def install() -> None:
    for stage, places in STAGES.items():
        for module_name, attribute in places:
            module = importlib.import_module(module_name)
            owner_name, _, name = attribute.rpartition(".")
            owner = getattr(module, owner_name) if owner_name else module
            if hasattr(owner, name):
                setattr(owner, name, timer(stage, getattr(owner, name)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("samples", type=int, nargs="?", default=100_000)
    args = parser.parse_args()
    import jampin
    from jampin.cli.main import main as jampin_main

    install()
    with tempfile.TemporaryDirectory() as folder:
        argv = ["sweep", "block_in_palm", f"--param=x=0.05:1.5:{args.samples}", "--out", folder,
                "--no-progress"]
        stdout, sys.stdout = sys.stdout, open("/dev/null", "w")
        wall, cpu, process = time.perf_counter(), time.thread_time(), time.process_time()
        try:
            jampin_main(argv)
        finally:
            WALL["total"] += time.perf_counter() - wall
            CPU["total"] += time.thread_time() - cpu
            beside = time.process_time() - process - CPU["total"]
            sys.stdout.close()
            sys.stdout = stdout
    n = args.samples
    print(f"jampin from {jampin.__file__}; {n} samples")
    print(f"{'stage':<22}{'wall s':>9}{'cpu s':>9}{'cpu us/sample':>15}")
    for stage in list(STAGES) + ["total"]:
        if stage in WALL:
            print(f"{stage:<22}{WALL[stage]:9.2f}{CPU[stage]:9.2f}{1e6 * CPU[stage] / n:15.2f}")
    rest = CPU["total"] - CPU.get("analyze_batch", 0.0)
    print(f"{'total - analyze_batch':<22}{'':9}{rest:9.2f}{1e6 * rest / n:15.2f}")
    print(f"{'beside: other threads':<22}{'':9}{beside:9.2f}{1e6 * beside / n:15.2f}")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak RSS {peak:.0f} MB")


if __name__ == "__main__":
    main()
