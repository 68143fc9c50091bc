"""A fingerprint of jampin's outputs: one SHA-256 per output, to show a refactor changes none.

Run it before and after a change (e.g. moving the modules of ``jampin/`` into
subpackages) and compare::

    python tools/output_fingerprint.py --out before.json
    ... the change ...
    python tools/output_fingerprint.py --compare before.json   # exit 1 if any item differs

``--dump DIR`` also writes the normalized text of every item to ``DIR`` (one file per
item), to ``diff`` two runs and see what changed; ``--demo`` adds ``jampin demo --out DIR``
(about 20 s more). Each item's SHA-256 is printed; ``--out PATH`` writes ``{item: sha256}``.
A run takes 15 to 30 s on 2 cores with numba's cache warm; the first run after the
modules move (or with an empty ``NUMBA_CACHE_DIR``) compiles the kernels again, about
2.5 min once.

What is fingerprinted
---------------------

1. **Every bundled scene file** (``bundled_files()``), through the command line run in
   this process (``main([...])``, which returns the exit code); each run gets a fresh
   temporary folder as ``--out`` and its item is the exit code, standard output, standard
   error and every file the run wrote (CSV, JSON manifest; the folder's file list too):

   * ``analyze FILE --json``; ``analyze FILE --out DIR`` (the text report, the manifest);
     ``analyze FILE --friction``; ``describe FILE``;
   * ``sweep FILE --json`` and ``sweep FILE --out DIR``: the file's own ``[sweep]``
     (today 4 to 40 samples, each run a second or two, boundaries refined);
   * for a ``[sweep]`` over a parameter: ``sweep FILE --param NAME=LO:HI:7 --json --out
     DIR``, LO and HI the first and last values of the ``[sweep]`` (read from the
     ``sweep FILE --json`` document, printed with ``repr``); a sweep over
     configurations has no ``--param`` form, and its item says so;
   * ``trajectory FILE --json`` and ``--out DIR`` when the file's ``[plan]`` names a
     trajectory; for a file that names none the item says so (no command is run). As
     no bundled file names one today, the item ``trajectory-fixture`` runs both on a
     copy of ``block_in_palm.toml`` whose ``[plan]`` gets ``trajectory = "push.csv"``, a
     27-sample CSV the script writes itself (the block pushed from x = 0.3 to 1.0, as
     in tests/test_trajectory_command.py), so it crosses the jam at x = 3/4.

2. **The test suite's scenes** (the builders of ``jampin.scenes``, table ``SCENES``): 12
   points evenly spaced over ``scene.default_range``, analysed by ``scene.analyze_batch``
   (item ``scene/NAME/analyze_batch``: ``batch.result(i)`` for every i) and by
   ``scene.analyze`` one at a time (item ``scene/NAME/analyze``). Every field of every
   ``JamResult`` is written out in declaration order, recursively through its
   dataclasses (failure, jamming matrix values/rows/columns/n_y/row_scale, conditioning,
   tolerances, exact proof): floats (numpy's too, array entries one by one) as
   ``float.hex`` so that any bitwise change shows (``-0.0``, NaN, inf included), arrays
   with their dtype and shape, enums by value, mappings as ordered pairs; then
   ``result.explain()``. A value of another type is an error (recorded, see below).

Normalizations (only what varies from run to run or from checkout to checkout)
------------------------------------------------------------------------------

Found by running twice (and from two checkouts) and diffing:

* **timings**: JSON ``"seconds": <number>`` (every result, the sweep) becomes
  ``"seconds": "<seconds>"``; in text, ``N samples, X s``, ``(N analyses, X s)``,
  ``analyses in X s``, ``(report took X s)`` and the analyze report's ``; X ms``
  after ``Phi_I``, the numbers becoming ``<t>``; the ``seconds`` field of a result
  (and of an exact proof) is left out of the scene items.
* **timestamps**: a manifest's ``"started"`` and ``"finished"`` become ``"<time>"``.
* **versions**: ``"jampin": "..."`` and ``"python": "..."`` (manifests, ``--json``)
  become ``"<version>"``.
* **the writing process**: a manifest's ``"pid"``, ``"pid_start"`` and ``"host"`` (which a
  later run reads to recognise a dead run's leftovers) become ``"<process>"`` / ``"<host>"``.
* **absolute paths**: the run's temporary folder becomes ``<tmp>``, the bundled
  scene files' folder ``<bundled>``, the package folder (``jampin/``) ``<package>``,
  the folder holding it ``<root>``, wherever they occur (stdout, stderr, CSV, JSON),
  including where a text report wraps a long path after a ``/`` onto the next line:
  so a fingerprint of one checkout compares with one of another, and a moved
  ``scenes/files`` folder still compares.
* **PNG pictures are excluded** (matplotlib's rendering and metadata): a PNG's name
  is kept in the folder's file list, not its bytes, and in a manifest its entry's
  ``"bytes"`` and ``"sha256"`` become ``"<png>"``. CSV and JSON entries of a manifest
  keep their sizes and SHA-256, which checks those files once more.

Nothing else is touched: numbers, their formatting, the order of keys and lines and
the JSON layout stay byte for byte.

Errors
------

Nothing is skipped silently: when a command or a scene cannot run (an exception,
including a failed import), the item's content is that error's type and message, so it
is fingerprinted too (and shows in ``--compare``); a nonzero exit code is simply part of
the item (exit codes 3, 4, 5 are verdicts).

After a refactor
----------------

Everything of jampin is imported lazily, inside functions, through ``ENTRY`` below
(name -> module path), with the builders listed in ``SCENES``; after moving modules,
edit only ``ENTRY`` (e.g. ``"main": "jampin.cli.main"`` -> ``"jampin.app.cli"``). The
command line, the builders, ``bundled_files`` and ``JamResult``'s fields are public API
and stay; the numba cache is rebuilt on the first run after a move (slower once).
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import enum
import fractions
import hashlib
import importlib
import io
import json
import math
import os
import re
import shutil
import sys
import tempfile
import time
from collections.abc import Callable, Mapping
from pathlib import Path

#: Where each thing the script uses lives: name -> module path. The only place to edit
#: after the package's modules move.
ENTRY = {
    "bundled_files": "jampin.files.scene_file",  # name -> path of every bundled scene file
    "main": "jampin.cli.main",  # the command line: main(argv) -> exit code
    "package": "jampin",  # the package itself (its folder, for path normalization)
    "block_in_palm": "jampin.scenes",  # the test suite's scene builders ...
    "block_in_palm_geometry": "jampin.scenes",
    "peg_in_hole": "jampin.scenes",
    "stacked_boxes": "jampin.scenes",
    "panda_push": "jampin.scenes",
    "panda_peg_in_hole": "jampin.scenes",
    "allegro_ball": "jampin.scenes",
    "block_in_palm_face": "jampin.scenes",
    "panda_face_push": "jampin.scenes",
}

#: The scene builders fingerprinted (each a name in ENTRY), and the points per scene.
SCENES = (
    "block_in_palm",
    "block_in_palm_geometry",
    "peg_in_hole",
    "stacked_boxes",
    "panda_push",
    "panda_peg_in_hole",
    "allegro_ball",
    "block_in_palm_face",
    "panda_face_push",
)
POINTS = 12

#: Samples of the small ``--param NAME=LO:HI:N`` sweep.
PARAM_SAMPLES = 7


def entry(name: str):
    """The object ``name`` of ENTRY, imported now (``"package"``: the module itself)."""
    module = importlib.import_module(ENTRY[name])
    return module if name == "package" else getattr(module, name)


# --- normalization ----------------------------------------------------------------------

TEXT_TIMINGS = (
    (re.compile(r"(\d+ samples, )\d+(?:\.\d+)? s\b"), r"\1<t> s"),
    (re.compile(r"(\d+ analyses, )\d+(?:\.\d+)? s\)"), r"\1<t> s)"),
    (re.compile(r"(analyses in )\d+(?:\.\d+)? s\b"), r"\1<t> s"),
    (re.compile(r"(\(report took )\d+(?:\.\d+)? s\)"), r"\1<t> s)"),
    (re.compile(r"(Phi_I [^;\n]*; )\d+(?:\.\d+)? ms\b"), r"\1<t> ms"),
)
JSON_NUMBER = r"(?:-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?|null|NaN|-?Infinity)"
JSON_FIELDS = (
    (re.compile(r'("seconds":\s*)' + JSON_NUMBER), r'\1"<seconds>"'),
    (re.compile(r'("(?:started|finished)":\s*)"[^"]*"'), r'\1"<time>"'),
    (re.compile(r'("(?:jampin|python)":\s*)"[^"]*"'), r'\1"<version>"'),
    (re.compile(r'("(?:pid|pid_start)":\s*)' + JSON_NUMBER), r'\1"<process>"'),
    (re.compile(r'("host":\s*)"[^"]*"'), r'\1"<host>"'),
    (
        re.compile(r'("name":\s*"[^"]*\.png",\s*"bytes":\s*)\d+(,\s*"sha256":\s*)"[0-9a-f]*"'),
        r'\1"<png>"\2"<png>"',
    ),
)


def path_pattern(path: str) -> re.Pattern:
    """``path`` as a regular expression that also matches it wrapped after a ``/``
    (a text report breaks a long path onto an indented next line)."""
    parts = path.split("/")
    return re.compile(r"/(?:\n *)?".join(re.escape(part) for part in parts))


class Normalizer:
    """Replaces what varies between runs and checkouts (see the module docstring)."""

    def __init__(self) -> None:
        package = Path(entry("package").__file__).resolve().parent
        folders = {Path(path).resolve().parent for path in entry("bundled_files")().values()}
        places = [(str(folder), "<bundled>") for folder in folders]
        places += [(str(package), "<package>"), (str(package.parent), "<root>")]
        places.sort(key=lambda place: -len(place[0]))  # a folder before its parent
        self.places = [(path_pattern(path), name) for path, name in places]

    def __call__(self, text: str, tmp: Path | None = None) -> str:
        replacements = []
        if tmp is not None:
            for variant in {str(tmp), str(tmp.resolve())}:
                replacements.append((path_pattern(variant), "<tmp>"))
        for pattern, name in [*replacements, *self.places]:
            text = pattern.sub(name, text)
        for pattern, replacement in TEXT_TIMINGS + JSON_FIELDS:
            text = pattern.sub(replacement, text)
        return text


# --- the command line ---------------------------------------------------------------------


def error_text(error: BaseException) -> str:
    """An error as the content of its item: type and message (no traceback: its paths and
    line numbers would change with any edit)."""
    return f"error: {type(error).__name__}: {error}\n"


def run_command(argv: list[str], normalize: Normalizer, out: Path | None = None,
                tmp: Path | None = None) -> str:
    """Run ``main(argv)`` in this process: exit code, stdout, stderr and, with ``out``,
    every file the run wrote there (PNG by name only), normalized."""
    stdout, stderr = io.StringIO(), io.StringIO()
    try:
        main = entry("main")
        with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
            code = main(argv)
        head = f"exit code: {code}\n"
    except BaseException as error:  # noqa: BLE001  (SystemExit from argparse too)
        if isinstance(error, KeyboardInterrupt):
            raise
        head = error_text(error)
    parts = [
        "command: " + " ".join(argv) + "\n",
        head,
        "--- stdout\n" + stdout.getvalue(),
        "--- stderr\n" + stderr.getvalue(),
    ]
    if out is not None:
        names = sorted(p.name for p in out.iterdir()) if out.is_dir() else []
        parts.append("--- files\n" + "".join(f"{name}\n" for name in names))
        for name in names:
            path = out / name
            if name.lower().endswith(".png"):
                parts.append(f"--- file {name}: PNG, excluded\n")
            elif path.is_file():
                content = path.read_bytes().decode("utf-8", "backslashreplace")
                parts.append(f"--- file {name}\n" + content)
            else:
                parts.append(f"--- {name}: not a file\n")
    return normalize("".join(parts), tmp)


def scene_table(path: Path, section: str, key: str) -> object:
    """``[section] key`` of a scene file (TOML), or None."""
    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover
        import tomli as tomllib
    table = tomllib.loads(path.read_text()).get(section, {})
    return table.get(key) if isinstance(table, dict) else None


def file_items(name: str, path: Path, normalize: Normalizer, work: Path) -> dict[str, str]:
    """The command-line items of one bundled scene file."""
    items: dict[str, str] = {}
    counter = iter(range(10**6))

    def run(label: str, args: list[str], out: bool = False) -> str:
        tmp = work / f"{name}-{next(counter)}"
        tmp.mkdir()
        argv = [*args, "--out", str(tmp / "out")] if out else args
        text = run_command(argv, normalize, tmp / "out" if out else None, tmp)
        items[f"file/{name}/{label}"] = text
        return text

    file = str(path)
    run("analyze --json", ["analyze", file, "--json"])
    run("analyze --out", ["analyze", file], out=True)
    run("analyze --friction", ["analyze", file, "--friction"])
    run("describe", ["describe", file])
    document = run("sweep --json", ["sweep", file, "--json", "--no-progress"])
    run("sweep --out", ["sweep", file, "--no-progress"], out=True)

    label = f"sweep --param LO:HI:{PARAM_SAMPLES} --json --out"
    try:
        parameter = scene_table(path, "sweep", "parameter")
        if parameter is None:
            items[f"file/{name}/{label}"] = (
                "not run: the file's [sweep] lists configurations, no parameter\n"
            )
        else:
            stdout = document.split("--- stdout\n", 1)[1].split("--- stderr\n", 1)[0]
            values = json.loads(stdout)["values"]
            spec = f"{parameter}={float(values[0])!r}:{float(values[-1])!r}:{PARAM_SAMPLES}"
            run(label, ["sweep", file, "--param", spec, "--json", "--no-progress"], out=True)
    except Exception as error:  # noqa: BLE001
        items[f"file/{name}/{label}"] = error_text(error)

    try:
        named = scene_table(path, "plan", "trajectory")
    except Exception as error:  # noqa: BLE001
        items[f"file/{name}/trajectory"] = error_text(error)
    else:
        if named is None:
            items[f"file/{name}/trajectory"] = "not run: the file's [plan] names no trajectory\n"
        else:
            run("trajectory --json", ["trajectory", file, "--json"])
            run("trajectory --out", ["trajectory", file], out=True)
    return items


def trajectory_fixture(normalize: Normalizer, work: Path) -> dict[str, str]:
    """``trajectory --json`` and ``--out`` on block_in_palm with a trajectory CSV written here."""
    items: dict[str, str] = {}
    folder = work / "trajectory-fixture"
    folder.mkdir()
    try:
        source = entry("bundled_files")()["block_in_palm"]
        text = source.read_text()
        if "[plan]\n" not in text:
            raise ValueError("block_in_palm.toml has no '[plan]' line")
        scene = text.replace("[plan]\n", '[plan]\ntrajectory = "push.csv"\n', 1)
        (folder / "scene.toml").write_text(scene)
        rows = ["t,block_planar[0],block_planar[1],block_planar[2],block_planar[3],finger_joint"]
        for k in range(27):
            t = k / 26
            x = 0.3 + 0.7 * t
            rows.append(",".join(repr(v) for v in (t, x, 0.0, 1.0, 0.0, math.atan2(1.0, x))))
        (folder / "push.csv").write_text("\n".join(rows) + "\n")
    except Exception as error:  # noqa: BLE001
        return {"trajectory-fixture/block_in_palm": error_text(error)}
    scene = str(folder / "scene.toml")
    for label, args, out in (
        ("trajectory --json", ["trajectory", scene, "--json"], None),
        ("trajectory --out", ["trajectory", scene, "--out", str(folder / "out")], folder / "out"),
    ):
        text = run_command(args, normalize, out, folder)
        items[f"trajectory-fixture/block_in_palm/{label}"] = text
    return items


def demo_item(normalize: Normalizer, work: Path) -> dict[str, str]:
    """``jampin demo --out DIR`` (only with ``--demo``)."""
    folder = work / "demo"
    folder.mkdir()
    out = folder / "out"
    argv = ["demo", "--out", str(out), "--no-progress"]
    return {"demo --out": run_command(argv, normalize, out, folder)}


# --- the test suite's scenes ---------------------------------------------------------------


def exact_value(value, skip: frozenset[str] = frozenset({"seconds"})):
    """``value`` as plain JSON-able data that keeps every bit: floats by ``float.hex``."""
    import numpy as np  # a dependency of jampin, not jampin itself

    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, enum.Enum):
        return {"enum": type(value).__name__, "value": exact_value(value.value)}
    if isinstance(value, (int, np.integer)) and not isinstance(value, np.bool_):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, (float, np.floating)):
        return "float " + float(value).hex()
    if isinstance(value, fractions.Fraction):
        return f"fraction {value.numerator}/{value.denominator}"
    if isinstance(value, np.ndarray):
        return {
            "array": str(value.dtype),
            "shape": list(value.shape),
            "data": [exact_value(v) for v in value.ravel(order="C").tolist()]
            if value.dtype != object
            else [exact_value(v) for v in value.ravel(order="C")],
        }
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {
            f.name: "<excluded: varies run to run>"
            if f.name in skip
            else exact_value(getattr(value, f.name))
            for f in dataclasses.fields(value)
        }
    if isinstance(value, Mapping):
        return {"mapping": [[exact_value(k), exact_value(v)] for k, v in value.items()]}
    if isinstance(value, (tuple, list)):
        return [exact_value(v) for v in value]
    raise TypeError(f"no exact form for a {type(value).__module__}.{type(value).__qualname__}")


def result_text(result) -> str:
    """Every field of a JamResult (minus ``seconds``), exactly, then ``explain()``."""
    return json.dumps(exact_value(result), indent=1) + "\n--- explain\n" + result.explain() + "\n"


def scene_items(name: str, normalize: Normalizer) -> dict[str, str]:
    """``analyze_batch`` and ``analyze`` of builder ``name`` at POINTS points of its range."""
    import numpy as np

    key = f"scene/{name}"
    try:
        scene = entry(name)()
        lo, hi = scene.default_range
        s = np.linspace(float(lo), float(hi), POINTS)
    except Exception as error:  # noqa: BLE001
        return {f"{key}/build": error_text(error)}
    head = f"scene {name}, default_range {float(lo).hex()} {float(hi).hex()}, {POINTS} points\n"
    items = {}
    for label, analyse in (
        ("analyze_batch", lambda: list(iter_batch(scene.analyze_batch(s)))),
        ("analyze", lambda: [scene.analyze(float(v)) for v in s]),
    ):
        try:
            results = analyse()
            parts = [head] + [
                f"=== s = {float(v).hex()} ({float(v)!r})\n" + result_text(r)
                for v, r in zip(s, results)
            ]
            items[f"{key}/{label}"] = normalize("".join(parts))
        except Exception as error:  # noqa: BLE001
            items[f"{key}/{label}"] = head + error_text(error)
    return items


def iter_batch(batch):
    """``batch.result(i)`` for every i."""
    return (batch.result(i) for i in range(len(batch)))


# --- the fingerprint ---------------------------------------------------------------------


def collect(demo: bool = False, progress: Callable[[str], None] | None = None) -> dict[str, str]:
    """Every item's normalized text, by item name."""
    items: dict[str, str] = {}
    try:
        normalize = Normalizer()
        files = entry("bundled_files")()
    except Exception as error:  # noqa: BLE001
        return {"setup": error_text(error)}
    work = Path(tempfile.mkdtemp(prefix="jampin-fingerprint-"))
    try:
        for name, path in files.items():
            if progress:
                progress(f"file {name}")
            items.update(file_items(name, Path(path), normalize, work))
        if progress:
            progress("trajectory fixture")
        items.update(trajectory_fixture(normalize, work))
        if demo:
            if progress:
                progress("demo")
            items.update(demo_item(normalize, work))
        for name in SCENES:
            if progress:
                progress(f"scene {name}")
            items.update(scene_items(name, normalize))
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return items


def digest(text: str) -> str:
    """SHA-256 of an item's text (UTF-8)."""
    return hashlib.sha256(text.encode("utf-8", "surrogateescape")).hexdigest()


def safe_name(item: str) -> str:
    """A file name for an item's ``--dump`` file."""
    return re.sub(r"[^A-Za-z0-9._-]+", "_", item).strip("_") + ".txt"


def main(argv: list[str] | None = None) -> int:
    """The command: print the fingerprint; ``--compare``: exit 1 if any item differs."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument(
        "--out", metavar="PATH", help="write the fingerprint {item: sha256} as JSON"
    )
    parser.add_argument(
        "--compare", metavar="PATH", help="compare with a saved fingerprint; exit 1 if any differs"
    )
    parser.add_argument("--dump", metavar="DIR", help="write every item's normalized text into DIR")
    parser.add_argument(
        "--demo", action="store_true", help="also fingerprint 'jampin demo --out DIR' (~20 s)"
    )
    parser.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    args = parser.parse_args(argv)

    start = time.perf_counter()

    def say(text: str) -> None:
        print(f"[{time.perf_counter() - start:6.1f} s] {text}", file=sys.stderr)

    progress = None if args.quiet else say
    if progress:
        try:
            progress(f"jampin from {os.path.dirname(entry('package').__file__)}")
        except Exception as error:  # noqa: BLE001  (collect records it as the item "setup")
            progress(error_text(error).strip())
    items = collect(args.demo, progress)
    fingerprint = {item: digest(text) for item, text in sorted(items.items())}
    for item, sha in fingerprint.items():
        print(f"{sha}  {item}")
    print(f"{len(fingerprint)} items, {time.perf_counter() - start:.1f} s", file=sys.stderr)

    if args.dump:
        folder = Path(args.dump)
        folder.mkdir(parents=True, exist_ok=True)
        for item, text in items.items():
            (folder / safe_name(item)).write_text(text, errors="surrogateescape")
    if args.out:
        Path(args.out).write_text(json.dumps(fingerprint, indent=1, sort_keys=True) + "\n")
    if args.compare:
        saved = json.loads(Path(args.compare).read_text())
        differing = [
            item
            for item in sorted(set(saved) | set(fingerprint))
            if saved.get(item) != fingerprint.get(item)
        ]
        for item in differing:
            why = "new" if item not in saved else "gone" if item not in fingerprint else "differs"
            print(f"DIFFERENT ({why}): {item}")
        total = len(set(saved) | set(fingerprint))
        print(f"{len(differing)} of {total} items differ from {args.compare}")
        return 1 if differing else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
