"""What the first command after a fresh install costs: kernel compiles, cold vs warm.

    python benchmarks/first_run.py                 # cold/warm CPU of each command
    python benchmarks/first_run.py --kernels main  # per-kernel compile table (main or sweep)
    PYTHONPATH=/path/to/checkout python benchmarks/first_run.py ...

``cold_warm(command)`` runs ``python -m jampin <command>`` in a subprocess with a fresh, empty
``NUMBA_CACHE_DIR`` (cold: every kernel it meets is compiled and saved there), then again with
the same folder (warm: every kernel loads from it), and reports the child's CPU time
(``resource.getrusage(RUSAGE_CHILDREN)`` deltas, user + system [s]), its wall time [s] and the
files the cold run left in the folder. The extra CPU of a fresh install is cold - warm. It also
counts the kernel files in the checkout's own ``__pycache__`` folders before and after: with
``NUMBA_CACHE_DIR`` set, numba neither reads nor writes there, so the count must not change.

``--kernels COMMAND`` runs the command in this process (fresh ``NUMBA_CACHE_DIR`` set before
numba is imported) with a listener on numba's ``numba:compile`` events and prints, per kernel,
the signatures compiled and the compile seconds (CPU of this process, exclusive of nested kernel compiles,
inclusive of the kernel's inlined stages). It also checks that every jampin kernel's cache
folder is the given ``NUMBA_CACHE_DIR`` (not a ``__pycache__`` of the checkout).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# name -> arguments of ``jampin``; "{out}" is replaced by a fresh temporary folder. Every command
# also runs with that folder as its working directory, so bare ``jampin`` (the README's main job,
# ``jampin demo``: it writes ./jampin-output) writes there too.
COMMANDS = {
    "main": [],
    "sweep": ["sweep", "block_in_palm", "--param=x=0.05:1.5:100000", "--out", "{out}", "--no-progress"],
}


def main_arguments(name: str, out: str) -> list[str]:
    """The ``jampin`` arguments of a named command, writing into ``out``."""
    return [a.replace("{out}", out) for a in COMMANDS[name]]


def child_run(arguments: list[str], cache: str, cwd: str) -> dict:
    """One ``python -m jampin ARGS`` in ``cwd`` with ``NUMBA_CACHE_DIR=cache``: child CPU [s], wall [s], exit."""
    env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONPATH=os.environ.get("PYTHONPATH", str(ROOT)))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    wall = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "jampin", *arguments], env=env, cwd=cwd,
                          capture_output=True, check=False)
    wall = time.perf_counter() - wall
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"cpu_s": cpu, "wall_s": wall, "exit": done.returncode, "stderr": done.stderr.decode()[-2000:]}


def cache_files(cache: str) -> int:
    """How many jampin kernel cache files (``*.jampin.nbi`` / ``.nbc``) are under ``cache``."""
    return sum(1 for p in Path(cache).rglob("*.jampin.nb*"))


def child_package_folder() -> str:
    """The folder of the ``jampin`` package the child processes import (PYTHONPATH's)."""
    env = dict(os.environ, PYTHONPATH=os.environ.get("PYTHONPATH", str(ROOT)))
    done = subprocess.run([sys.executable, "-c", "import jampin, os; print(os.path.dirname(jampin.__file__))"],
                          env=env, capture_output=True, check=True, text=True)
    return done.stdout.strip()


def cold_warm(name: str) -> dict:
    """Cold then warm run of a named command (see :data:`COMMANDS`) on one fresh cache folder.

    Returns cold and warm child CPU [s] and wall [s], their difference ``extra_cpu_s``, the exit
    codes and ``cache_files`` (the files the cold run wrote; the warm run must add none).
    """
    checkout = child_package_folder()
    in_checkout = cache_files(checkout)
    with tempfile.TemporaryDirectory(prefix="jampin-cold-") as cache:
        runs = {}
        for phase in ("cold", "warm"):
            with tempfile.TemporaryDirectory(prefix="jampin-out-") as out:
                runs[phase] = child_run(main_arguments(name, out), cache, out)
            runs[phase]["cache_files"] = cache_files(cache)
        cold, warm = runs["cold"], runs["warm"]
        return {
            "command": " ".join(["jampin", *main_arguments(name, "DIR")]),
            "cold_cpu_s": cold["cpu_s"], "warm_cpu_s": warm["cpu_s"],
            "cold_wall_s": cold["wall_s"], "warm_wall_s": warm["wall_s"],
            "extra_cpu_s": cold["cpu_s"] - warm["cpu_s"],
            "exit": (cold["exit"], warm["exit"]),
            "cache_files": cold["cache_files"], "warm_added_files": warm["cache_files"] - cold["cache_files"],
            "checkout_files_written": cache_files(checkout) - in_checkout,
            "stderr": cold["stderr"] if cold["exit"] not in (0, 3, 4, 5) else "",
        }


def kernel_compiles(name: str) -> dict:
    """Run a named command in this process on a fresh cache; per kernel: signatures and compile seconds.

    Must run before numba or jampin is imported in this process (``NUMBA_CACHE_DIR`` is read
    once). Returns ``{"kernels": {qualified name: {"signatures": [...], "seconds": s}},
    "cpu_s": process CPU of the command [s], "outside_cache": [kernels cached elsewhere]}``.
    """
    cache = tempfile.mkdtemp(prefix="jampin-kernels-")
    os.environ["NUMBA_CACHE_DIR"] = cache
    from numba.core import event

    kernels: dict[str, dict] = {}
    stack: list[list] = []  # [start, seconds spent in nested compiles, kernel name]

    def name_of(dispatcher) -> str:
        return f"{dispatcher.py_func.__module__.removeprefix('jampin.')}.{dispatcher.py_func.__qualname__}"

    class Compiles(event.Listener):
        def on_start(self, ev):
            stack.append([time.process_time(), 0.0, name_of(ev.data["dispatcher"])])

        def on_end(self, ev):
            start, nested, key = stack.pop()
            total = time.process_time() - start
            if stack:
                stack[-1][1] += total
            dispatcher = ev.data["dispatcher"]
            entry = kernels.setdefault(key, {"signatures": [], "seconds": 0.0, "dispatcher": dispatcher,
                                             "within": set()})
            entry["signatures"].append(", ".join(str(a) for a in ev.data["args"]))
            entry["seconds"] += total - nested
            if key.startswith("numba.") and stack:  # which jampin kernel's compile asked for numba's helper
                entry["within"].add(next((f[2] for f in reversed(stack) if not f[2].startswith("numba.")), "?"))

    event.register("numba:compile", Compiles())
    from jampin.cli.main import main as jampin_main

    here = os.getcwd()
    with tempfile.TemporaryDirectory(prefix="jampin-out-") as out:
        os.chdir(out)
        cpu = time.process_time()
        try:
            with contextlib.redirect_stdout(io.StringIO()):
                jampin_main(main_arguments(name, out))
        finally:
            cpu = time.process_time() - cpu
            os.chdir(here)
    outside = sorted(k for k, e in kernels.items()
                     if not getattr(e["dispatcher"]._cache, "_cache_path", "uncached").startswith(cache))
    for entry in kernels.values():
        del entry["dispatcher"]
    return {"kernels": kernels, "cpu_s": cpu, "outside_cache": outside, "cache_files": cache_files(cache)}


def print_kernels(name: str, result: dict) -> None:
    """The per-kernel table of :func:`kernel_compiles`, most expensive first."""
    kernels = result["kernels"]
    print(f"\n== kernels compiled by: {' '.join(['jampin', *main_arguments(name, 'DIR')])} ==")
    print(f"  {'kernel':<58} {'sigs':>4} {'compile CPU s':>13}")
    for key, entry in sorted(kernels.items(), key=lambda kv: -kv[1]["seconds"]):
        print(f"  {key:<58} {len(entry['signatures']):>4} {entry['seconds']:>13.2f}")
        if entry["within"]:
            print(f"      (within {', '.join(sorted(entry['within']))})")
        if len(entry["signatures"]) > 1:
            for signature in entry["signatures"]:
                print(f"      ({signature[:110]})")
    total = sum(e["seconds"] for e in kernels.values())
    sigs = sum(len(e["signatures"]) for e in kernels.values())
    print(f"  {'total: ' + str(len(kernels)) + ' kernels':<58} {sigs:>4} {total:>13.2f}")
    print(f"  command CPU in this process {result['cpu_s']:.1f} s; cache files {result['cache_files']}; "
          f"kernels cached outside NUMBA_CACHE_DIR "
          f"(numba's own helpers are not cached: they compile into their caller): {result['outside_cache'] or 'none'}")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kernels", metavar="COMMAND", choices=list(COMMANDS), help="per-kernel table of one command")
    parser.add_argument("--only", default=",".join(COMMANDS), help=f"commands of {list(COMMANDS)}")
    args = parser.parse_args(argv)
    if args.kernels:
        print_kernels(args.kernels, kernel_compiles(args.kernels))
        return
    print(f"{'command':<72} {'cold CPU':>9} {'warm CPU':>9} {'extra':>7} {'cold wall':>10} {'files':>6}")
    for name in args.only.split(","):
        r = cold_warm(name.strip())
        print(f"{r['command']:<72} {r['cold_cpu_s']:>8.1f}s {r['warm_cpu_s']:>8.1f}s {r['extra_cpu_s']:>6.1f}s "
              f"{r['cold_wall_s']:>9.1f}s {r['cache_files']:>6}  exit {r['exit']}, warm added {r['warm_added_files']}, "
              f"written to the checkout {r['checkout_files_written']}")
        if r["stderr"]:
            print(r["stderr"])


if __name__ == "__main__":
    main()
