"""The commands of ``jampin``: one function per command, ``args`` in, exit code out."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Mapping, Sequence
from contextlib import AbstractContextManager, nullcontext
from pathlib import Path

import numpy as np

from jampin import __version__
from jampin.cli.exit_codes import UsageError, exit_code
from jampin.cli.json_output import plain, result_dict, sweep_dict
from jampin.cli.manifest import OutputRun
from jampin.cli.output import demo_pictures, sweep_outputs, write_scene_picture, write_sweep_picture
from jampin.cli.sweep import TABLE_SAMPLES, parse_param
from jampin.cli.sweep_report import sweep_report
from jampin.cli.text import WIDTH, clip, emit, friction_lines, header, result_report, wrap
from jampin.exceptions import JampinError
from jampin.files.scene_file import BuiltScene, SceneFile, SceneSource, bundled_files, load, resolve


def parse_assignments(items: Sequence[str] | None, option: str) -> dict[str, float]:
    """``NAME=VALUE`` strings as a dict of floats."""
    values = {}
    for item in items or ():
        name, sep, text = item.partition("=")
        try:
            values[name.strip()] = float(text)
        except ValueError:
            sep = ""
        if not sep or not name.strip():
            raise UsageError(f"{option} {item!r}: expected NAME=NUMBER, e.g. {option} mu=0.3")
    return values


def command_analyze(args: argparse.Namespace) -> int:
    """``jampin analyze SCENE``."""
    file = load(resolve(args.scene))
    values = file.values(parse_assignments(args.set, "--set"))
    built = file.build(values)
    analyzer = built.analyzer
    result = file.analyze_plan(built, file.plan(built, values))
    code = exit_code([result.verdict])
    if args.json:
        print(
            json.dumps(
                {
                    "jampin": __version__,
                    "scene": file.name,
                    "file": str(file.path),
                    "parameters": values,
                    "exit_code": code,
                    "result": result_dict(result, analyzer.position_labels),
                },
                indent=1,
            )
        )
    else:
        emit(header(file, values) + result_report(result, analyzer.position_labels))
    if args.friction:
        mu = ", ".join(f"{n} {m:g}" for n, m in zip(analyzer.contact_names, analyzer.mu))
        lines = ["critical friction scale k (every mu times k; nominal mu:"] + [
            f"  {part}" for part in wrap(mu + ")", WIDTH - 2)
        ]
        stream = sys.stderr if args.json else sys.stdout
        stream.write(
            "\n".join(lines + friction_lines(built, file.plan(built, values), "at the plan")) + "\n"
        )
    if args.out:
        details = {"parameters": values, "exit_code": code}
        with output_run(args, file.name, "", {file.name: file.source}, details) as run:
            written = run.add(write_scene_picture(file, built, values, Path(args.out)))
            if written is not None:
                print(f"wrote {written}", file=sys.stderr)
    return code


def command_sweep(args: argparse.Namespace) -> int:
    """``jampin sweep SCENE [--param ...]``."""
    file = load(resolve(args.scene))
    fixed = file.values(parse_assignments(args.set, "--set"))
    if args.param:
        parameter, s_values = parse_param(args.param, file)
    elif file.sweep is not None:
        parameter, s_values = file.sweep.parameter, file.sweep.values
    else:
        raise UsageError(
            f"{file.path} has no [sweep] section: give --param NAME=LO:HI[:N]; parameters: "
            f"{', '.join(sorted(file.parameters)) or '(none)'}"
        )
    if parameter in fixed and args.set and parameter in parse_assignments(args.set, "--set"):
        raise UsageError(f"--set {parameter}=... and a sweep over {parameter}: choose one")
    progress = False if args.no_progress else None
    details = {
        "parameters": {k: v for k, v in fixed.items() if k != parameter},
        "sweep": {
            "parameter": parameter,
            "samples": len(s_values),
            "from": float(s_values[0]),
            "to": float(s_values[-1]),
        },
    }
    with output_run(args, file.name, "_sweep", {file.name: file.source}, details) as run:
        folder = Path(args.out) if args.out else None
        done, search = sweep_outputs(  # the table first: it survives whatever the refinement does
            file, parameter, s_values, fixed, progress, folder if run else None,
            workers=args.workers, scheduler=args.scheduler, keep=args.json,
            assemble=args.json or args.all or len(s_values) <= TABLE_SAMPLES,
            written=lambda path: print(f"wrote {run.add(path)}", file=sys.stderr),
        )
        code = exit_code(done.summary.verdicts)
        if args.json:
            data = sweep_dict(file, parameter, done.swept, done.results, done.position_labels, fixed, search, code)
            print(json.dumps(data, indent=1))
        else:
            emit(sweep_report(file, parameter, done, fixed, args.all, search))
        if run is not None:
            picture = run.add(write_sweep_picture(file, parameter, s_values, folder, fixed))
            if picture is not None:
                print(f"wrote {picture}", file=sys.stderr)
            else:
                print(
                    f"no picture: {parameter} is not a plan parameter swept over an interval",
                    file=sys.stderr,
                )
    return code


def output_run(
    args: argparse.Namespace,
    name: str,
    suffix: str,
    scene_files: Mapping[str, SceneSource],
    details: Mapping[str, object],
) -> AbstractContextManager[OutputRun | None]:
    """The run's manifest in ``--out`` (:class:`OutputRun`), or None without ``--out``."""
    if not args.out:
        return nullcontext(None)
    command = list(getattr(args, "argv", None) or sys.argv[1:])
    return OutputRun(Path(args.out), name, suffix, command, scene_files, plain(details))


def described_configuration(
    file: SceneFile, built: BuiltScene, values: Mapping[str, float]
) -> tuple[np.ndarray, str, list[str]]:
    """The configuration ``describe`` shows, what to call it, and lines saying where it comes from.

    ``[plan] q`` when the file has one; else the first sample of ``[plan] trajectory``
    (the plan comes from the trajectory, as for ``jampin trajectory``); else, or when that
    file cannot be read, the model's reference configuration.
    """
    plan = file.document.get("plan")
    if isinstance(plan, Mapping) and "q" in plan:
        return file.plan(built, values).q, "the plan", []
    reference = built.robot.neutral()
    if not isinstance(plan, Mapping) or "trajectory" not in plan:
        return reference, "the reference configuration", wrap(
            "plan: [plan] has no q and names no trajectory: give the trajectory file to "
            "jampin trajectory; joints and contacts are shown at the model's reference configuration", WIDTH)
    from jampin.files.trajectory_files import load_trajectory  # only for a trajectory plan

    path = plan["trajectory"]
    try:
        path = file.trajectory_plan(built, values)[0]
        samples = load_trajectory(path, built.analyzer.model)
    except JampinError as error:
        return reference, "the reference configuration", wrap(
            f"plan: from the trajectory {path}, which cannot be read ({error}); joints and "
            "contacts are shown at the model's reference configuration", WIDTH)
    t = samples.times
    return samples.q[0], "the trajectory's first sample", wrap(
        f"plan: from the trajectory {path} (jampin trajectory): {len(t)} samples, t = {t[0]:.6g} "
        f"to {t[-1]:.6g} s, velocities read off the samples; shown at its first sample, t = {t[0]:.6g} s", WIDTH)


def describe_lines(file: SceneFile, built: BuiltScene, values: Mapping[str, float]) -> list[str]:
    """What a scene file builds: joints and their roles, collision objects, contacts at the plan
    (or, without ``[plan] q``, at the configuration :func:`described_configuration` chooses)."""
    import pinocchio as pin

    analyzer, robot = built.analyzer, built.robot
    model = analyzer.model
    data = model.createData()
    q, at, origin = described_configuration(file, built, values)
    pin.forwardKinematics(model, data, q)
    roles = analyzer.partition.joint_roles

    def vector(values: np.ndarray) -> str:
        return "[" + ", ".join(f"{v:.6g}" for v in values) + "]"

    lines = origin + [
        f"model       nq = {model.nq}, nv = {model.nv}, gravity {vector(model.gravity.linear)} m/s^2",
        f"joints at {at}: type, role; q, and the joint origin in the world [m]",
    ]
    for j in range(1, model.njoints):
        joint, name = model.joints[j], model.names[j]
        role = roles[name].value if name in roles else "-"
        lines.append(f"  {name:<28}{joint.shortname().removeprefix('JointModel'):<14}{role}")
        lines.append(
            clip(
                f"      q {vector(q[joint.idx_q : joint.idx_q + joint.nq])}"
                f"  origin {vector(data.oMi[j].translation)}",
                WIDTH,
            )
        )
    lines.append("collision objects (names for [[contact_pairs]]): shape, body")
    for item in robot.geometry.geometryObjects:
        body = model.names[item.parentJoint] if item.parentJoint else "universe"
        lines.append(clip(f"  {item.name:<28}{type(item.geometry).__name__:<16}{body}", WIDTH))
    lines.append(f"contacts at {at}: mode, mu; point [m] and normal (force on B) in the world")
    for bound in analyzer.bound_contacts:
        try:
            points, normals = bound.locate(data)
        except JampinError as error:
            lines += [f"  {part}" for part in wrap(f"cannot locate: {error}", WIDTH - 2)]
            continue
        for k, name in enumerate(bound.names):
            lines.append(f"  {name:<28}{bound.modes[k].value:<9}mu {bound.mu[k]:g}")
            lines.append(
                clip(f"      point {vector(points[k])}  normal {vector(normals[k])}", WIDTH)
            )
    return lines


def command_describe(args: argparse.Namespace) -> int:
    """``jampin describe SCENE``: the names and places a scene file can use."""
    file = load(resolve(args.scene))
    values = file.values(parse_assignments(args.set, "--set"))
    built = file.build(values)
    emit(header(file, values) + describe_lines(file, built, values))
    return 0


def command_scenes(args: argparse.Namespace) -> int:
    """``jampin scenes [NAME]``: list the bundled scene files, or print one."""
    files = bundled_files()
    if args.name:
        if args.name not in files:
            raise UsageError(f"no bundled scene {args.name!r}; bundled: {', '.join(files)}")
        sys.stdout.write(files[args.name].read_text())
        return 0
    lines = [
        "bundled scene files: jampin analyze NAME, jampin sweep NAME;",
        "copy one to start your own: jampin scenes NAME > my_scene.toml",
    ]
    width = max(len(name) for name in files) + 2
    for name, path in files.items():
        file = load(path)
        lines.append(f"  {name:<{width}}{clip(file.description, WIDTH - width - 2)}")
    lines.append(f"folder: {next(iter(files.values())).parent}" if files else "(none)")
    emit(lines)
    return 0


def command_demo(args: argparse.Namespace) -> int:
    """``jampin demo``: every bundled scene along its default sweep (the main job)."""
    files = {name: load(path) for name, path in bundled_files().items()}  # each read once
    with output_run(args, "demo", "", {name: file.source for name, file in files.items()}, {}) as run:
        written = demo_scenes(args, files, run)
        if run is not None:
            written += [run.add(path) for path in demo_pictures(Path(args.out))]
            emit(
                [
                    "",
                    "sweep tables (CSV) and pictures (PNG) written to",
                    f"  {Path(args.out).resolve()}:",
                ]
                + [f"  {path.name}" for path in written]
            )
    return 0


def demo_scenes(
    args: argparse.Namespace, files: Mapping[str, SceneFile], run: OutputRun | None
) -> list[Path]:
    """The demo's report on every bundled scene; returns the files written into ``--out``."""
    written: list[Path] = []
    for k, file in enumerate(files.values()):
        fixed = file.values()
        lines = [] if k == 0 else [""]
        if file.sweep is None:
            built = file.build(fixed)
            result = file.analyze_plan(built, file.plan(built, fixed))
            emit(
                lines + header(file, fixed) + result_report(result, built.analyzer.position_labels)
            )
            continue
        parameter, s_values = file.sweep.parameter, file.sweep.values
        done, search = sweep_outputs(
            file, parameter, s_values, fixed, False if args.no_progress else None,
            None if run is None else run.folder, assemble=len(s_values) <= TABLE_SAMPLES,
            written=lambda path: written.append(run.add(path)),
        )
        lines += sweep_report(file, parameter, done, fixed, search=search, exit_line=False)
        built = file.build(fixed)
        if search is not None and built.analyzer.planar:
            lines.append(
                "critical friction scale k (every mu times k) at a quarter, half, three quarters:"
            )
            for fraction in (0.25, 0.5, 0.75):
                s_value = float(s_values[0] + fraction * (s_values[-1] - s_values[0]))
                point = file.plan(built, {**fixed, parameter: s_value})
                lines += friction_lines(built, point, f"{parameter} = {s_value:.6g}")
        emit(lines)
        if run is not None:
            picture = write_sweep_picture(file, parameter, s_values, run.folder, fixed)
            if picture is not None:
                written.append(run.add(picture))
    return written
