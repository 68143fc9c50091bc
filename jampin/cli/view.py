"""``jampin view SCENE``: serve a scene file in the browser until Ctrl-C."""

from __future__ import annotations

import argparse
import sys

from jampin.cli.commands import parse_assignments
from jampin.cli.exit_codes import UsageError
from jampin.cli.sweep import parse_param
from jampin.files.scene_file import load, resolve

VIEW_HELP = "look at the scene in the browser, with a slider along its plan"
VIEW_DESCRIPTION = (
    "serve the scene on 127.0.0.1 and print the address (with a token; only that page may "
    "connect): the robot and workpieces, the "
    "contacts with their normals, friction cones and sliding directions, each contact "
    "coloured by the verdict, and a slider (and play button) along the scene's [sweep], "
    "--param or --trajectory; Ctrl-C stops. Needs the 'view' extra: pip install 'jampin[view]'"
)


def view_arguments(sub: argparse.ArgumentParser) -> None:
    """Options of ``jampin view`` (beyond SCENE and --set, which every scene command has)."""
    sub.add_argument(
        "--param",
        metavar="NAME=LO:HI[:N]",
        help="the slider's parameter, as for jampin sweep (default: the file's [sweep])",
    )
    sub.add_argument(
        "--trajectory", metavar="FILE",
        help="the slider along a trajectory file instead (CSV with header t,<coordinates>, or "
        ".npz with t, q, names; as for jampin trajectory)",
    )
    sub.add_argument(
        "--port", type=int, default=0,
        help="TCP port on 127.0.0.1 (default 0: any free port; a busy port: the next free one)",
    )
    sub.add_argument("--fps", type=float, default=10.0, help="positions per second when playing")
    sub.add_argument(
        "--lighting", choices=("plain", "environment"), default="plain",
        help="plain (default): lamps; environment: image-based lighting, glossier, but a "
        "browser without a GPU needs 10-20 s more for the first frame",
    )


def command_view(args: argparse.Namespace) -> int:
    """``jampin view SCENE``: returns 0 once interrupted."""
    from jampin.browser.serve import view  # viser and the viewer's modules, only when viewing

    file = load(resolve(args.scene))
    assigned = parse_assignments(args.set, "--set")
    fixed = file.values(assigned)
    parameter, values = parse_param(args.param, file) if args.param else (None, None)
    if parameter in assigned:
        raise UsageError(f"--set {parameter}=... and a slider along {parameter}: choose one")
    if args.trajectory and args.param:
        raise UsageError("--trajectory and --param: choose one")
    viewer = view(
        file, parameter=parameter, values=values, fixed=fixed, trajectory=args.trajectory,
        port=args.port, fps=args.fps, lighting=args.lighting,
    )
    print(f"jampin view: {file.name} at {viewer.url} (Ctrl-C to stop)", flush=True)
    print(f"  {len(viewer.frames)} positions along {viewer.frames.parameter}", file=sys.stderr)
    viewer.wait()
    return 0
