"""jampin benchmarks: measured / target ratios, side by side, in one run.

    python benchmarks/run.py                 # everything (a few minutes on 2 cores)
    python benchmarks/run.py --quick         # smaller counts (under a minute)
    python benchmarks/run.py --json out.json # also save the numbers
    python benchmarks/run.py --compare A.json B.json   # B / A for every number
    python benchmarks/run.py --only analyze,sweep      # some sections

Sections: ``analyze`` (analyze() per configuration vs the hand-written floor,
per registered scene), ``sweep`` (looped vs batched throughput), ``lp`` (the
jam LP in Clarabel, fresh and with setup reuse, vs HiGHS through
``highspy`` directly, verdicts compared), ``decide`` (the decision alone on
``panda_push``'s systems: vertex certificates vs the margin LP), ``memory`` (RSS over a 10⁶-
configuration sweep), ``scaling`` (cost vs contacts and joints: table and
``benchmarks/scaling.png``), ``mujoco`` (time to a verdict vs simulating the
push, when ``benchmarks/mujoco_block_in_palm.py`` is present), ``trajectory`` (``check_trajectory``
samples per second on a long Panda push, and one OMPL motion check of 7 samples, IK excluded),
``first_run`` (extra CPU of ``jampin`` and of a first sweep on an empty kernel cache:
``benchmarks/first_run.py``).

Timings are wall-clock (``time.perf_counter``) medians and 95th percentiles
over repeats after a warm-up, plus CPU time (``time.process_time``), which is
steadier on a shared machine. Each target is printed as measured / target
(≥ 1 meets it for throughputs and speed-ups; ≤ 1 for ratios to the floor).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import scenes as registry  # noqa: E402

import jampin  # noqa: E402
from jampin import Verdict  # noqa: E402
from jampin.decision.certificate import METHODS, MarginPrograms  # noqa: E402
from jampin.decision.margin_lp import decide_by_lp  # noqa: E402
from jampin.scenes import block_in_palm  # noqa: E402

RESULTS: dict[str, dict] = {}
FLOOR: dict[str, float] = {}  # the pure-Python floor of this run [µs], once measured


def timed(function, number: int, repeats: int, warmup: int = 1) -> dict:
    """Per-call wall and CPU time of ``function()`` [µs]: median and p95 over repeats."""
    for _ in range(warmup):
        for _ in range(max(number // 10, 1)):
            function()
    walls, cpus = [], []
    for _ in range(repeats):
        wall, cpu = time.perf_counter(), time.process_time()
        for _ in range(number):
            function()
        walls.append((time.perf_counter() - wall) / number * 1e6)
        cpus.append((time.process_time() - cpu) / number * 1e6)
    return {
        "median_us": float(np.median(walls)),
        "p95_us": float(np.percentile(walls, 95)),
        "cpu_median_us": float(np.median(cpus)),
    }


def line(label: str, measured: float, target: float | None = None, unit: str = "", better: str = "higher") -> None:
    """Print one measurement and, if given, its ratio to the target."""
    text = f"  {label:<58} {measured:>12.4g} {unit:<10}"
    if target is not None:
        ratio = measured / target
        ok = ratio >= 1.0 if better == "higher" else ratio <= 1.0
        text += f" target {target:g}: ratio {ratio:.3g} {'MET' if ok else 'MISSED'}"
    print(text)


def section_analyze(quick: bool) -> None:
    """analyze() per configuration, vs the floor where one is written."""
    from floor import block_in_palm_bare_pinocchio, block_in_palm_floor, block_in_palm_python_floor

    print("\n== analyze() per configuration (µs) ==")
    number, repeats = (200, 5) if quick else (1000, 9)
    out = {}
    for name, entry in registry.REGISTRY.items():
        try:
            scene = registry.load(name)
        except Exception as error:  # a scene from a branch not merged yet
            print(f"  {name:<30} pending: {type(error).__name__}: {str(error)[:70]}")
            out[name] = {"pending": f"{type(error).__name__}: {error}"}
            continue
        lo, hi = scene.default_range
        points = [scene.plan(float(s)) for s in np.linspace(lo, hi, 16)]
        analyzer = scene.analyzer
        cycle = iter(range(10**12))

        def one():
            p = points[next(cycle) % len(points)]
            try:
                analyzer.analyze(p.q, p.v_plan, p.tau, p.jammed)
            except jampin.JampinError:
                pass

        stats = timed(one, number, repeats)
        batch_n = 256 if quick else 2048
        values = np.linspace(lo, hi, batch_n)
        planned = [scene.plan(float(s)) for s in values]  # plans are not timed (some integrate)
        try:
            batch = timed(lambda: analyzer.analyze_points(planned), 1, 3)
            stats["batched_us_per_config"] = batch["median_us"] / batch_n
        except jampin.JampinError as error:
            stats["batched_us_per_config"] = math.nan
            stats["batched_error"] = str(error)
        if getattr(scene, "plan_batch", None) is not None:  # the vectorized plan: all of it timed
            stats["plan_batch_us_per_config"] = timed(lambda: scene.analyze_batch(values), 1, 3)["median_us"] / batch_n
        line(f"{name}: analyze() median (p95 {stats['p95_us']:.0f}, cpu {stats['cpu_median_us']:.0f})", stats["median_us"], unit="µs")
        line(f"{name}: analyze_points (planned points) per configuration", stats["batched_us_per_config"], unit="µs")
        if "plan_batch_us_per_config" in stats:
            line(f"{name}: scene.analyze_batch (plan_batch + analysis) per configuration", stats["plan_batch_us_per_config"], unit="µs")
        if name == "block_in_palm":
            floor = block_in_palm_floor(scene)
            python_floor = block_in_palm_python_floor(scene)
            bare_pinocchio = block_in_palm_bare_pinocchio(scene)
            xs = np.linspace(lo, hi, 16)
            for x in xs:  # both floors answer like analyze()
                result, hand, plain = scene.analyze(float(x)), floor(float(x)), python_floor(float(x))
                assert np.allclose(hand[0], result.intensities, rtol=1e-9, equal_nan=True)
                assert np.allclose(plain[0], result.intensities, rtol=1e-9, equal_nan=True)
                assert plain[3] == (result.verdict is Verdict.IMPOSSIBLE)
            qs = [tuple(float(v) for v in p.q) for p in points]  # planned, like analyze()'s points
            cycle2 = iter(range(10**12))
            floor_stats = timed(lambda: floor(float(xs[next(cycle2) % 16])), number, repeats)
            cycle3 = iter(range(10**12))
            plain_stats = timed(lambda: python_floor.at_q(qs[next(cycle3) % 16]), number, repeats)
            stats["floor"], stats["python_floor"] = floor_stats, plain_stats
            line("block_in_palm: numpy floor (hand-written, Pinocchio + numpy) median", floor_stats["median_us"], unit="µs")
            line("block_in_palm: pure-Python floor (hand-derived, plain floats) median", plain_stats["median_us"], unit="µs")
            FLOOR["us"], FLOOR["cpu_us"] = plain_stats["median_us"], plain_stats["cpu_median_us"]
            stats["ratio_to_floor"] = stats["median_us"] / FLOOR["us"]
            stats["cpu_ratio_to_floor"] = stats["cpu_median_us"] / FLOOR["cpu_us"]
            line("TARGET block_in_palm: analyze() / pure-Python floor (wall)", stats["ratio_to_floor"], 1.0, "x", better="lower")
            line("TARGET block_in_palm: analyze() / pure-Python floor (cpu)", stats["cpu_ratio_to_floor"], 1.0, "x", better="lower")
            line("block_in_palm: analyze() / numpy floor (wall)", stats["median_us"] / floor_stats["median_us"], unit="x")
            if "plan_batch_us_per_config" in stats:
                stats["batched_ratio_to_floor"] = stats["plan_batch_us_per_config"] / FLOOR["us"]
                line("TARGET block_in_palm: scene.analyze_batch per config / pure-Python floor",
                     stats["batched_ratio_to_floor"], 0.1, "x", better="lower")
                bare_qs = np.array([p.q for p in planned])
                bare = timed(lambda: bare_pinocchio(bare_qs), 1, 5)["median_us"] / batch_n
                batched = timed(lambda: scene.analyze_batch(values), 1, 5)["median_us"] / batch_n  # side by side
                stats["bare_pinocchio_us_per_config"] = bare
                stats["batched_ratio_to_bare"] = batched / bare
                line("block_in_palm: bare Pinocchio calls per configuration (Python loop)", bare, unit="µs")
                line("TARGET block_in_palm: scene.analyze_batch per config / bare Pinocchio calls",
                     stats["batched_ratio_to_bare"], 1.5, "x", better="lower")
        elif name == "panda_push" and "us" in FLOOR:
            stats["ratio_to_floor"] = stats["median_us"] / FLOOR["us"]
            stats["cpu_ratio_to_floor"] = stats["cpu_median_us"] / FLOOR["cpu_us"]
            line("TARGET panda_push: analyze() / pure-Python floor (wall)", stats["ratio_to_floor"], 6.0, "x", better="lower")
            line("TARGET panda_push: analyze() / pure-Python floor (cpu)", stats["cpu_ratio_to_floor"], 6.0, "x", better="lower")
        out[name] = stats
    for panda in ("panda_push", "panda_peg_in_hole"):
        if panda in out and "median_us" in out[panda]:
            line(f"TARGET {panda}: analyses per second per core", 1e6 / out[panda]["median_us"], 5000, "1/s")
    RESULTS["analyze"] = out


def section_sweep(quick: bool) -> None:
    """Looped vs batched sweep of block-in-palm (configurations per second)."""
    print("\n== sweep throughput, block-in-palm (configurations/s) ==")
    scene = block_in_palm()
    lo, hi = scene.default_range
    n_loop, n_batch = (1000, 20000) if quick else (5000, 200000)
    loop_time = min(
        jampin.sweep(lambda x: scene.analyze(x), np.linspace(lo, hi, n_loop), progress=False).seconds
        for _ in range(2)
    )
    batch_time = min(jampin.sweep(scene, np.linspace(lo, hi, n_batch), progress=False).seconds for _ in range(3))
    looped, batched = n_loop / loop_time, n_batch / batch_time
    line("looped analyze()", looped, unit="1/s")
    line("TARGET batched sweep(scene) (chunks of 4096)", batched, 300000, "1/s")
    if "us" in FLOOR:
        line("TARGET batched sweep per configuration / pure-Python floor", 1e6 / batched / FLOOR["us"], 0.1, "x", better="lower")
    line("batched / looped", batched / looped, 20, "x")
    count = 10**6  # the target's own size even with --quick: a scaled 10⁵ run would count the start-up ten times
    runs = [cli_sweep_seconds(count) for _ in range(CLI_RUNS)]  # the target is "every run": the worst counts
    for k, run in enumerate(runs, 1):
        line(f"jampin sweep of {count} samples, run {k}: whole process, start-up, first chunk",
             run["seconds"], unit=f"s ({run['start-up']:.2f} s, {run['first-chunk']:.2f} s;"
             f" {run['cpu']:.2f} s CPU)")
    worst = max(runs, key=lambda run: run["seconds"])
    line(f"TARGET jampin sweep of {count} block-in-palm samples with its CSV (wall, whole process, "
         f"worst of {CLI_RUNS})", worst["seconds"], 8.0, "s", better="lower")
    line(f"TARGET jampin sweep start-up (process start to first chunk, worst of {CLI_RUNS})",
         max(run["start-up"] for run in runs), 1.0, "s", better="lower")
    line(f"jampin sweep first chunk analysed (numba's kernels loaded, worst of {CLI_RUNS})",
         max(run["first-chunk"] for run in runs), unit="s")
    RESULTS["sweep"] = {"looped_per_s": looped, "batched_per_s": batched, "speedup": batched / looped,
                        "cli_seconds": worst["seconds"], "cli_samples": count, "cli_runs": runs}


CLI_RUNS = 3
"""Processes of the whole-command rows (their target holds in every run)."""


def cli_sweep_seconds(count: int) -> dict[str, float]:
    """One process of ``jampin sweep block_in_palm --param x=0.05:1.5:count --out DIR --no-progress``.

    Returns wall seconds from just before the process is spawned: ``seconds`` to its exit,
    ``start-up`` to the first chunk about to be analysed (modules imported, scene file
    read and built) and ``first-chunk`` to that chunk done (numba's kernels loaded), the
    last two from the process's own ``time.monotonic()`` stamps on stderr
    (``JAMPIN_STAMPS``, :data:`jampin.cli.sweep.STAMPS`); ``cpu``: its user + system CPU
    seconds. Note: a machine with ``PYTHONDONTWRITEBYTECODE`` set and no bytecode cache
    of jampin compiles jampin's modules in every process (about 0.2 s of the start-up).
    """
    import subprocess
    import tempfile

    env = {**os.environ, "JAMPIN_STAMPS": "1"}
    with tempfile.TemporaryDirectory() as folder:
        before = os.times()
        start, spawned = time.perf_counter(), time.monotonic()
        run = subprocess.run(
            [sys.executable, "-m", "jampin", "sweep", "block_in_palm", f"--param=x=0.05:1.5:{count}",
             "--out", folder, "--no-progress"],
            check=False, capture_output=True, text=True, env=env,
        )
        seconds = time.perf_counter() - start
        after = os.times()
    stamps = {}
    for text in run.stderr.splitlines():
        words = text.split()
        if words[:2] == ["jampin:", "stamp"] and len(words) == 4:
            stamps[words[2]] = float(words[3]) - spawned
    return {"seconds": seconds, "start-up": stamps.get("start-up", math.nan),
            "first-chunk": stamps.get("first-chunk", math.nan),
            "cpu": (after.children_user - before.children_user) + (after.children_system - before.children_system)}


def lp_problems(count: int) -> list[tuple[np.ndarray, int, Verdict]]:
    """Margin LPs of systems analyses had to solve (no row decided): 2-row systems from the slider-finger scene
    and n-row systems from the arm scenes of the scaling section."""
    import scaling

    scene = registry.slider_finger()
    analyzer = scene.analyzer
    rng = np.random.default_rng(5)
    problems = []
    while len(problems) < count // 2:
        x, pivot = rng.uniform(0.2, 1.4), rng.uniform(-0.6, 0.1)
        q = np.array([pivot, math.atan2(1.0, x - pivot), x, 0.0, 1.0, 0.0])
        v = rng.choice([-1.0, 1.0], 2) * rng.uniform(0.2, 2.0, 2)
        result = analyzer.analyze(q, v)
        if result.method in ("lp", "vertices"):  # the systems no single row decides
            problems.append((result.jamming_matrix.normalized, result.jamming_matrix.n_y, result.verdict))
    seed = 0
    while len(problems) < count:
        analyzer, q, v, tau = scaling.arm(3 + seed % 6, seed)
        seed += 1
        result = analyzer.analyze(q, v, tau)
        if result.method in ("lp", "vertices"):  # the systems no single row decides
            problems.append((result.jamming_matrix.normalized, result.jamming_matrix.n_y, result.verdict))
    return problems


def highs_margin(normalized: np.ndarray, n_y: int, highs=None) -> float:
    """The margin t* of the same LP by HiGHS through highspy directly (no scipy wrapper).

    ``highs``: a ``highspy.Highs`` to reuse (its model is replaced), else a fresh one.
    """
    import highspy

    m, k = normalized.shape
    if highs is None:
        highs = highspy.Highs()
        highs.setOptionValue("output_flag", False)
    lp = highspy.HighsLp()
    lp.num_col_, lp.num_row_ = k + 1, m
    lp.col_cost_ = np.r_[np.zeros(k), -1.0]
    lp.col_lower_ = np.r_[-np.ones(n_y), np.zeros(k - n_y), -highspy.kHighsInf]
    lp.col_upper_ = np.r_[np.ones(k), highspy.kHighsInf]
    lp.row_lower_ = np.full(m, -highspy.kHighsInf)
    lp.row_upper_ = np.zeros(m)
    dense = np.hstack([-normalized, np.ones((m, 1))])
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_ = np.arange(0, m * (k + 2), m, dtype=np.int32)
    lp.a_matrix_.index_ = np.tile(np.arange(m, dtype=np.int32), k + 1)
    lp.a_matrix_.value_ = dense.T.ravel()
    highs.passModel(lp)
    highs.run()
    if highs.getModelStatus() != highspy.HighsModelStatus.kOptimal:
        return math.nan
    return float(highs.getSolution().col_value[k])


def section_lp(quick: bool) -> None:
    """The jam LP: Clarabel fresh, Clarabel with setup reuse, HiGHS; verdicts compared."""
    print("\n== the jam LP: Clarabel vs HiGHS on the analyses' own LPs ==")
    problems = lp_problems(40 if quick else 200)
    tolerances = jampin.Tolerances()
    programs = MarginPrograms()
    import highspy

    reused_highs = highspy.Highs()
    reused_highs.setOptionValue("output_flag", False)
    highs_margin(*problems[0][:2], reused_highs)  # the banner of HiGHS's first run, before timing
    times = {"clarabel_fresh": [], "clarabel_reuse": [], "highs": [], "highs_reuse": []}
    agree = {"fresh_vs_analysis": 0, "reuse_vs_analysis": 0, "highs_vs_clarabel": 0}
    for normalized, n_y, verdict in problems:
        t = time.perf_counter()
        fresh = decide_by_lp(normalized, n_y, tolerances)
        times["clarabel_fresh"].append(time.perf_counter() - t)
        t = time.perf_counter()
        reused = decide_by_lp(normalized, n_y, tolerances, programs)
        times["clarabel_reuse"].append(time.perf_counter() - t)
        t = time.perf_counter()
        margin = highs_margin(normalized, n_y)
        times["highs"].append(time.perf_counter() - t)
        t = time.perf_counter()
        highs_margin(normalized, n_y, reused_highs)
        times["highs_reuse"].append(time.perf_counter() - t)
        highs_verdict = (
            Verdict.POSSIBLE if margin >= tolerances.witness_margin
            else Verdict.IMPOSSIBLE if margin <= tolerances.certificate_residual
            else Verdict.UNDETERMINED
        )
        agree["fresh_vs_analysis"] += fresh.verdict is verdict
        agree["reuse_vs_analysis"] += reused.verdict is verdict
        agree["highs_vs_clarabel"] += highs_verdict is fresh.verdict
    medians = {k: float(np.median(v) * 1e6) for k, v in times.items()}
    shapes = sorted({p[0].shape for p in problems})
    print(f"  {len(problems)} LPs, shapes {shapes[:6]}{' ...' if len(shapes) > 6 else ''}")
    for key, value in medians.items():
        what = "margin only, highspy" if key.startswith("highs") else "decide incl. proof check"
        line(f"{key} ({what}) median", value, unit="µs/LP")
    line("HiGHS (highspy, margin only, no proof) / Clarabel-reuse time", medians["highs"] / medians["clarabel_reuse"], unit="x")
    line("Clarabel fresh / reuse time", medians["clarabel_fresh"] / medians["clarabel_reuse"], unit="x")
    for key, value in agree.items():
        line(f"verdicts agree: {key}", value / len(problems), 1.0, "fraction")
    RESULTS["lp"] = {"count": len(problems), "median_us": medians, "agreement": {k: v / len(problems) for k, v in agree.items()},
                     "setups": programs.setups, "updates": programs.updates}


def section_decide(quick: bool) -> None:
    """The decision alone on panda_push's jamming systems: vertex certificates vs the LP."""
    from jampin.decision.certificate import decide_batch

    print("\n== the decision alone, panda_push (µs per system) ==")
    scene = registry.load("panda_push")
    lo, hi = scene.default_range
    systems = [scene.analyze(float(s)).jamming_matrix for s in np.linspace(lo, hi, 16)]
    systems = [m for m in systems if m is not None]
    tolerances = jampin.Tolerances()
    programs = MarginPrograms()
    number, repeats = (100, 3) if quick else (500, 7)
    cycle = iter(range(10**12))
    stacks = [(m.normalized[None], np.ones((1, m.shape[0]), dtype=bool), m.n_y) for m in systems]

    def batch_of_one():
        stack, rows, n_y = stacks[next(cycle) % len(stacks)]
        return decide_batch(stack, rows, n_y, tolerances, programs)

    methods = {METHODS[int(batch_of_one().method[0])] for _ in stacks}
    fast = timed(batch_of_one, number, repeats)
    cycle2 = iter(range(10**12))
    lp = timed(lambda: decide_by_lp(systems[next(cycle2) % len(systems)].normalized,
                                     systems[0].n_y, tolerances, programs), number, repeats)
    line(f"decide_batch (batch of one; methods {sorted(methods)}) median", fast["median_us"], unit="µs")
    line("the margin LP with setup reuse and its proof check (before) median", lp["median_us"], unit="µs")
    line("LP / decide_batch", lp["median_us"] / fast["median_us"], unit="x")
    RESULTS["decide"] = {"decide_batch": fast, "lp": lp, "methods": sorted(methods)}


def rss_mb() -> float:
    """Resident set size of this process [MB] (Linux /proc)."""
    with open("/proc/self/statm") as handle:
        return int(handle.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1e6


def section_memory(quick: bool) -> None:
    """RSS over a 10⁶-configuration sweep: per chunk (flat) and for the full result."""
    from jampin.plan.sweep import sweep_chunks

    print("\n== memory over a long sweep (RSS, MB) ==")
    scene = block_in_palm()
    n = 100_000 if quick else 1_000_000
    s = np.linspace(0.05, 1.5, n)
    samples, codes = [], np.empty(n, dtype=int)
    start_rss = rss_mb()
    t = time.perf_counter()
    for first, batch in sweep_chunks(scene, s, 4096):
        codes[first : first + len(batch)] = batch.verdict
        samples.append(rss_mb())
    streamed = time.perf_counter() - t
    growth = max(samples[len(samples) // 10 :]) - samples[len(samples) // 10]
    line(f"streamed {n} configurations: RSS after 10% of chunks", samples[len(samples) // 10], unit="MB")
    line("streamed: RSS growth from 10% to the end (flat = ~0)", growth, unit="MB")
    line("streamed throughput", n / streamed, 100000, "1/s")
    import tracemalloc

    tracemalloc.start()
    traced = []
    for first, batch in sweep_chunks(scene, s[: 60 * 4096], 4096):
        del batch
        traced.append(tracemalloc.get_traced_memory()[0])
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    line("tracemalloc: live bytes after chunk 10 -> last (flat = ~0)", (traced[-1] - traced[9]) / 1e6, unit="MB")
    line("tracemalloc: peak working set of one chunk of 4096", peak / 1e6, unit="MB")
    before = rss_mb()
    t = time.perf_counter()
    result = jampin.sweep(scene, s, progress=False)
    full = time.perf_counter() - t
    after = rss_mb()
    arrays = sum(getattr(result, f).nbytes for f in ("s", "margins", "intensities", "position_efforts",
                                                     "jamming_matrices", "failed_condition", "statics_condition"))
    arrays += 8 * n  # the verdict tuple's references
    line("sweep(scene) result arrays", arrays / 1e6, unit="MB")
    line("sweep(scene) RSS increase (result + chunk working set)", after - before, unit="MB")
    RESULTS["memory"] = {"configurations": n, "stream_rss_growth_mb": growth,
                         "traced_growth_mb": (traced[-1] - traced[9]) / 1e6, "traced_chunk_peak_mb": peak / 1e6, "stream_per_s": n / streamed,
                         "full_rss_increase_mb": after - before, "full_result_mb": arrays / 1e6,
                         "full_seconds": full, "start_rss_mb": start_rss}
    del result


def section_scaling(quick: bool) -> None:
    """Cost vs number of joints (arm pushing a box) and contacts (hand): table and PNG."""
    import scaling

    print("\n== scaling (µs per analysis; LP where a row does not decide) ==")
    number = 50 if quick else 300
    rows = []
    for family, sizes, build in (("arm joints", range(3, 17), scaling.arm), ("hand contacts", range(4, 9), scaling.hand)):
        for size in sizes if not quick else list(sizes)[::3]:
            analyzer, q, v, tau = build(size)
            result = analyzer.analyze(q, v, tau)
            single = timed(lambda: analyzer.analyze(q, v, tau), number, 3)["median_us"]
            batch_n = 256
            qs, vs, taus = np.tile(q, (batch_n, 1)), np.tile(v, (batch_n, 1)), np.tile(tau, (batch_n, 1))
            batched = timed(lambda: analyzer.analyze_batch(qs, vs, taus), 1, 3)["median_us"] / batch_n
            rows.append({"family": family, "size": size, "nv": analyzer.model.nv, "contacts": len(analyzer.contact_names),
                         "jammed": result.jamming_matrix.shape[0], "columns": result.jamming_matrix.shape[1],
                         "verdict": result.verdict.value, "method": result.method,
                         "analyze_us": single, "batched_us": batched})
    print(f"  {'family':<14}{'size':>5}{'nv':>5}{'k':>4}{'rows':>6}{'cols':>6}  {'verdict':<12}{'method':<7}{'analyze µs':>12}{'batched µs':>12}")
    for r in rows:
        print(f"  {r['family']:<14}{r['size']:>5}{r['nv']:>5}{r['contacts']:>4}{r['jammed']:>6}{r['columns']:>6}  "
              f"{r['verdict']:<12}{r['method']:<7}{r['analyze_us']:>12.1f}{r['batched_us']:>12.1f}")
    analyzer, q, v, tau = scaling.hand(30)
    hand30 = timed(lambda: analyzer.analyze(q, v, tau), 10 if quick else 50, 3)
    result = analyzer.analyze(q, v, tau)
    line(f"TARGET hand, 30 contacts: analyze() ({result.verdict.value}, {result.method})", hand30["median_us"], 1500, "µs", better="lower")
    RESULTS["scaling"] = rows
    RESULTS["hand30"] = hand30
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        figure, axes = plt.subplots(1, 2, figsize=(10, 4))
        for axis, family in zip(axes, ("arm joints", "hand contacts")):
            part = [r for r in rows if r["family"] == family]
            sizes = [r["size"] for r in part]
            axis.plot(sizes, [r["analyze_us"] for r in part], "o-", label="analyze()")
            axis.plot(sizes, [r["batched_us"] for r in part], "s-", label="analyze_batch (per config, with LP)")
            axis.set_xlabel(family)
            axis.set_ylabel("µs per analysis")
            axis.set_ylim(bottom=0)
            axis.grid(True, alpha=0.3)
            axis.legend()
        figure.suptitle("jampin cost vs problem size (synthetic 3D scenes, benchmarks/scaling.py)")
        figure.tight_layout()
        figure.savefig(HERE / "scaling.png", dpi=110)
        print(f"  plot: {HERE / 'scaling.png'}")
    except Exception as error:  # the table is the result; the plot is a convenience
        print(f"  no plot: {error}")


def section_mujoco(quick: bool) -> None:
    """Time to a verdict along the block-in-palm plan: jampin vs simulating the push in MuJoCo."""
    print("\n== jampin vs a MuJoCo simulation of the push ==")
    try:
        module = __import__(registry.MUJOCO.split(":")[0])
        simulate = getattr(module, registry.MUJOCO.split(":")[1])
        settings = getattr(module, "FAITHFUL", None) or module.Settings()
    except Exception as error:
        print(f"  pending: benchmarks/mujoco_block_in_palm.py not available here ({type(error).__name__}: {error})")
        RESULTS["mujoco"] = {"pending": str(error)}
        return
    repeats = 1 if quick else 3  # the same repeat policy for MuJoCo and jampin: median of repeats
    outcomes = sorted((simulate(settings) for _ in range(repeats)), key=lambda o: o.wall_time)
    outcome = outcomes[len(outcomes) // 2]
    scene = block_in_palm(mu=getattr(settings, "mu", 0.5))
    x0, x_end = getattr(settings, "x0", 0.3), getattr(settings, "x_end", 2.0)
    xs = np.arange(x0, x_end, 1e-3)
    runs = sorted((jampin.sweep(scene, xs, progress=False) for _ in range(repeats)), key=lambda r: r.seconds)
    result = runs[len(runs) // 2]
    leaves = next((a for a, b, va, vb in result.changes() if va is Verdict.IMPOSSIBLE), math.nan)
    line("MuJoCo simulate() wall time to a stall verdict", outcome.wall_time, unit="s")
    line(f"MuJoCo stall x ({outcome.reason})", outcome.x_stall if outcome.x_stall is not None else math.nan, unit="m")
    line(f"jampin sweep of {len(xs)} points (1 mm) wall time", result.seconds, unit="s")
    line("jampin: last x with jamming impossible", leaves, unit="m")
    line("MuJoCo time / jampin time (1 mm grid)", outcome.wall_time / result.seconds, 1000, "x")
    coarse = np.arange(x0, x_end, 1e-2)
    coarse_time = float(np.median([jampin.sweep(scene, coarse, progress=False).seconds for _ in range(repeats)]))
    line(f"jampin sweep of {len(coarse)} points (1 cm) wall time", coarse_time, unit="s")
    line("MuJoCo time / jampin time (1 cm grid)", outcome.wall_time / coarse_time, 1000, "x")
    RESULTS["mujoco"] = {"mujoco_s": outcome.wall_time, "x_stall": outcome.x_stall, "jampin_s": result.seconds,
                         "jampin_1cm_s": coarse_time, "ratio_1cm": outcome.wall_time / coarse_time,
                         "jampin_last_impossible": leaves, "ratio": outcome.wall_time / result.seconds}


def push_samples(count: int, start: tuple[float, float] = (0.45, 0.0), length: float = 0.2):
    """``count`` configurations of the panda_push plan, the hand from ``start`` along +x over
    ``length`` [m] (the scene's own IK, warm-started from the previous sample): scene, q (count, nq)."""
    import pinocchio as pin

    from jampin.scenes.panda_push import Grasp, hand_height, hand_ik, panda_push, place_box

    scene = panda_push(start=start, grip=10.0)
    model = scene.analyzer.model
    relative = pin.SE3(pin.rpy.rpyToMatrix(*Grasp().rpy), np.array(Grasp().offset))
    height, down = hand_height(Grasp(), relative), pin.rpy.rpyToMatrix(np.pi, 0.0, 0.0)
    q, samples = scene.plan(0.0).q, []
    for x in np.linspace(0.0, length, count):
        q = hand_ik(model, q, pin.SE3(down, np.array([start[0] + x, start[1], height])))
        q = q.copy()
        place_box(model, q, relative)
        samples.append(q)
    return scene, np.array(samples)


def section_trajectory(quick: bool) -> None:
    """check_trajectory throughput on the Panda push, and one OMPL motion check (IK excluded)."""
    from jampin.scenes.panda_push import RIGHT_FINGER

    print("\n== trajectories: check_trajectory and the OMPL motion validator, panda_push ==")
    out: dict[str, object] = {}
    count = 1000 if quick else 4000
    scene, q = push_samples(count)
    analyzer, tau = scene.analyzer, {RIGHT_FINGER: -10.0}
    t = np.linspace(0.0, 4.0, count)  # 0.2 m at 5 cm/s
    report = jampin.check_trajectory(analyzer, q, times=t, tau=tau)
    long_run = timed(lambda: jampin.check_trajectory(analyzer, q, times=t, tau=tau), 1, 3 if quick else 5, warmup=0)
    rate = count / (long_run["median_us"] * 1e-6)
    verdicts = sorted({v.value for v in report.verdicts})
    line(f"TARGET panda_push with coal geometry: check_trajectory samples/s ({count} samples, {verdicts})",
         rate, 25000, "1/s")
    cpu_rate = count / (long_run["cpu_median_us"] * 1e-6)
    line("  the same by CPU time (steadier on a shared machine)", cpu_rate, 25000, "1/s")
    out["long"] = {"samples": count, "per_s": rate, "cpu_per_s": cpu_rate, **long_run}
    from jampin.trajectory.path import sample_velocities

    v = sample_velocities(analyzer.model, t, q)
    v_two = v[:, analyzer.partition.group_two]
    model, data, plan = analyzer.model, analyzer.data, analyzer.kinematics_plan
    pieces = {
        "velocities from the path (sample_velocities)": lambda: sample_velocities(model, t, q),
        "analyze_batch (validation, Pinocchio, geometry, kernel, decision)": lambda: analyzer.analyze_batch(q, v_two, tau),
        "KinematicsPlan.evaluate (Pinocchio + coal geometry)": lambda: plan.evaluate(model, data, q, True),
    }
    for label, function in pieces.items():
        cost = timed(function, 1, 3, warmup=0)["median_us"] / count
        line(f"  per sample: {label}", cost, unit="µs")
        out[label] = cost
    try:
        from ompl import base as ob
    except ImportError:
        print("  one OMPL motion check: skipped: ompl not installed")
        RESULTS["trajectory"] = out
        return
    from jampin.planners.ompl import JamMotionValidator

    out["motion"] = motion_check(scene, analyzer, tau, ob, JamMotionValidator, quick)
    RESULTS["trajectory"] = out


def motion_check(scene, analyzer, tau, ob, validator_class, quick: bool) -> dict:
    """Time ``checkMotion`` on 7-sample motions (3 cm at 5 mm) of a real OMPL (x, y) space, the
    state → configuration map a lookup of configurations solved beforehand (IK excluded)."""
    import pinocchio as pin

    from jampin.scenes.panda_push import Grasp, hand_height, hand_ik, place_box

    model = analyzer.model
    relative = pin.SE3(pin.rpy.rpyToMatrix(*Grasp().rpy), np.array(Grasp().offset))
    height, down = hand_height(Grasp(), relative), pin.rpy.rpyToMatrix(np.pi, 0.0, 0.0)
    seed = scene.plan(0.0).q
    solved: dict[tuple[float, float], np.ndarray] = {}

    def configuration(state) -> np.ndarray:
        key = (round(state[0], 12), round(state[1], 12))
        if key not in solved:
            q = hand_ik(model, seed, pin.SE3(down, np.array([key[0], key[1], height]))).copy()
            place_box(model, q, relative)
            solved[key] = q
        return solved[key]

    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, 0.3), bounds.setHigh(0, 0.6), bounds.setLow(1, -0.1), bounds.setHigh(1, 0.1)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    validator = validator_class(si, analyzer, configuration, step=0.005, tau=tau)
    si.setMotionValidator(validator)
    si.setStateValidityChecker(lambda s: True)
    si.setup()
    rng = np.random.default_rng(3)
    motions = []
    for _ in range(8):  # 2.9 cm motions in random directions from the scene's start: 7 samples each
        x, y, heading = 0.45 + rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02), rng.uniform(-0.5, 0.5)
        a, b = space.allocState(), space.allocState()
        a[0], a[1] = x, y
        b[0], b[1] = x + 0.029 * np.cos(heading), y + 0.029 * np.sin(heading)
        motions.append((a, b))
    for a, b in motions:  # solve every sample's IK before timing
        validator.checkMotion(a, b)
    samples = {len(validator.check(a, b).times) for a, b in motions}
    verdicts = sorted({v.value for a, b in motions for v in validator.check(a, b).verdicts})
    cycle = iter(range(10**12))
    stats = timed(lambda: validator.checkMotion(*motions[next(cycle) % len(motions)]), 40 if quick else 200,
                  3 if quick else 5)
    validator.costs = type(validator.costs)()
    for a, b in motions * 5:
        validator.checkMotion(a, b)
    analysis = validator.costs.per_motion()[1] * 1e6
    line(f"TARGET panda_push: one motion check (7 samples, IK excluded; {sorted(samples)} samples, {verdicts})",
         stats["median_us"] / 1e3, 0.4, "ms", better="lower")
    line("  the same by CPU time", stats["cpu_median_us"] / 1e3, 0.4, "ms", better="lower")
    line("  of which check_trajectory (validator.costs.analysis_seconds)", analysis / 1e3, unit="ms")
    line("  per sample of the motion check", stats["median_us"] / max(samples), unit="µs")
    return {**stats, "analysis_us": analysis, "samples": sorted(samples)}


def section_first_run(quick: bool) -> None:
    """Extra CPU of the first command after a fresh install: cold - warm kernel cache.

    Each command runs twice in a subprocess on one fresh ``NUMBA_CACHE_DIR``
    (``benchmarks/first_run.py``); CPU is the child's user + system time. ``quick`` changes
    nothing: the target is defined on these two commands.
    """
    import first_run

    print("\n== first command after a fresh install (child CPU, cold = empty kernel cache) ==")
    RESULTS["first_run"] = {}
    for name in first_run.COMMANDS:
        run = first_run.cold_warm(name)
        line(f"{run['command'][:56]}: cold CPU", run["cold_cpu_s"], unit="s")
        line("  warm CPU (the same cache, second run)", run["warm_cpu_s"], unit="s")
        line("  cold wall", run["cold_wall_s"], unit="s")
        line(f"TARGET first command after a fresh install: extra CPU (cold - warm), {name}",
             run["extra_cpu_s"], 10.0, "s", better="lower")
        RESULTS["first_run"][name] = {key: run[key] for key in
                                      ("command", "cold_cpu_s", "warm_cpu_s", "cold_wall_s", "warm_wall_s",
                                       "extra_cpu_s", "cache_files", "checkout_files_written")}


SECTIONS = {
    "analyze": section_analyze,
    "sweep": section_sweep,
    "lp": section_lp,
    "decide": section_decide,
    "memory": section_memory,
    "scaling": section_scaling,
    "mujoco": section_mujoco,
    "trajectory": section_trajectory,
    "first_run": section_first_run,
}


def machine() -> dict:
    model = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    return {"cpu": model, "nproc": os.cpu_count(), "python": platform.python_version(),
            "numpy": np.__version__, "load_average": os.getloadavg(), "jampin": jampin.__version__}


def flatten(data, prefix=""):
    if isinstance(data, dict):
        for key, value in data.items():
            yield from flatten(value, f"{prefix}{key}.")
    elif isinstance(data, list):
        for i, value in enumerate(data):
            yield from flatten(value, f"{prefix}{i}.")
    elif isinstance(data, (int, float)) and not isinstance(data, bool):
        yield prefix[:-1], float(data)


def compare(a_path: str, b_path: str) -> None:
    """Print B / A for every number the two saved runs share."""
    a, b = (dict(flatten(json.load(open(p))["results"])) for p in (a_path, b_path))
    print(f"{'metric':<60}{'A':>14}{'B':>14}{'B/A':>10}")
    for key in sorted(set(a) & set(b)):
        ratio = b[key] / a[key] if a[key] else math.nan
        print(f"{key:<60}{a[key]:>14.5g}{b[key]:>14.5g}{ratio:>10.3g}")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller counts")
    parser.add_argument("--json", metavar="PATH", help="save the numbers as JSON")
    parser.add_argument("--compare", nargs=2, metavar=("A", "B"), help="compare two saved runs")
    parser.add_argument("--only", default=",".join(SECTIONS), help=f"comma-separated sections of {list(SECTIONS)}")
    args = parser.parse_args(argv)
    if args.compare:
        compare(*args.compare)
        return
    info = machine()
    print(f"machine: {info['cpu']}, nproc {info['nproc']}, load {info['load_average']}, "
          f"python {info['python']}, numpy {info['numpy']}")
    for name in args.only.split(","):
        SECTIONS[name.strip()](args.quick)
    if args.json:
        Path(args.json).write_text(json.dumps({"machine": info, "results": RESULTS}, indent=1, default=str))
        print(f"\nsaved {args.json}")


if __name__ == "__main__":
    main()
