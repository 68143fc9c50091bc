"""The ``jampin`` command: analyse scene files from a terminal or a script.

Subcommands (``jampin --help``, ``docs/cli.md``):

* ``jampin analyze SCENE``: the verdict at the scene's plan, with its proof;
* ``jampin sweep SCENE [--param NAME=LO:HI[:N]]``: verdicts along a parameter;
* ``jampin view SCENE``: the scene in the browser, with a slider along its plan;
* ``jampin scenes [NAME]``: list the bundled scene files, or print one;
* ``jampin describe SCENE``: joints, roles, collision objects and contacts at the plan;
* ``jampin trajectory SCENE [TRAJECTORY]``: verdict intervals along a trajectory file;
* ``jampin demo`` (also ``jampin`` alone): the main job on every bundled scene.

SCENE is a path to a TOML scene file or the name of a bundled one.
Exit codes (:data:`EXIT_CODES`) let scripts act on the verdict.
"""

from __future__ import annotations

import argparse
import os
import sys
import threading
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from jampin.cli.interrupt import catch_interrupts, interrupted_while_importing, running_as_command
from jampin.plan.interrupt_flag import was_interrupted

try:  # the commands' modules (plots, the viewer) may still be importing at Ctrl-C
    from jampin import __version__
    from jampin.cli.commands import (
        command_analyze,
        command_demo,
        command_describe,
        command_scenes,
        command_sweep,
    )
    from jampin.cli.exit_codes import (
        EXIT_BROKEN_PIPE,
        EXIT_CODES,
        EXIT_INTERRUPTED,
        EXIT_USAGE,
        UsageError,
        exit_code,
    )
    from jampin.cli.manifest import check_out_folder
    from jampin.cli.trajectory import command_trajectory, trajectory_arguments
    from jampin.cli.view import VIEW_DESCRIPTION, VIEW_HELP, command_view, view_arguments
    from jampin.exceptions import JampinError
except KeyboardInterrupt:
    interrupted_while_importing()
    raise

__all__ = ["COMMANDS", "EXIT_CODES", "UsageError", "exit_code", "main", "parser"]


@dataclass(frozen=True)
class Command:
    """One subcommand: its name, help line, options and the function that runs it.

    Attributes:
        name: the subcommand's name (``jampin NAME``).
        help: one line for ``jampin --help`` (and the subcommand's description).
        arguments: adds the subcommand's arguments to its parser.
        run: runs the command on the parsed arguments; returns the exit code.
        scene: the command takes ``SCENE`` and ``--set`` (and shows the exit codes).
        description: a longer description for ``jampin NAME --help`` (default ``help``).
    """

    name: str
    help: str
    arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]
    scene: bool = True
    description: str = ""


def scene_arguments(sub: argparse.ArgumentParser) -> None:
    """``SCENE`` and ``--set``, shared by the commands on one scene file."""
    sub.add_argument("scene", metavar="SCENE", help="scene file (.toml) or bundled scene name")
    sub.add_argument(
        "--set",
        action="append",
        metavar="NAME=VALUE",
        help="set a parameter of the scene file (repeatable)",
    )


def output_arguments(sub: argparse.ArgumentParser) -> None:
    """``--json`` and ``--out DIR``."""
    sub.add_argument("--json", action="store_true", help="print the full result as JSON")
    sub.add_argument("--out", metavar="DIR", help="write files (CSV, PNG) into DIR")


def progress_argument(sub: argparse.ArgumentParser) -> None:
    """``--no-progress``."""
    sub.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def analyze_arguments(sub: argparse.ArgumentParser) -> None:
    """Options of ``jampin analyze``."""
    output_arguments(sub)
    sub.add_argument(
        "--friction",
        action="store_true",
        help="also the friction scale k (all mu times k) at which the verdict changes",
    )


def sweep_arguments(sub: argparse.ArgumentParser) -> None:
    """Options of ``jampin sweep``."""
    output_arguments(sub)
    sub.add_argument(
        "--param",
        metavar="NAME=LO:HI[:N]",
        help="the parameter to sweep: NAME=LO:HI[:N] (N samples, default 50), NAME=V1,V2,... "
        "or NAME alone for the file's [sweep] values (default: the file's [sweep])",
    )
    sub.add_argument("--all", action="store_true", help="print every sample, however many")
    progress_argument(sub)
    where = sub.add_mutually_exclusive_group()
    where.add_argument(
        "--workers", type=int, metavar="N", help="analyse in N worker processes on this machine"
    )
    where.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="analyse on the workers of this Dask scheduler, e.g. tcp://10.0.0.5:8786",
    )


def describe_arguments(sub: argparse.ArgumentParser) -> None:
    """Options of ``jampin describe`` (none beyond SCENE and --set)."""


def scenes_arguments(sub: argparse.ArgumentParser) -> None:
    """Options of ``jampin scenes``."""
    sub.add_argument("name", nargs="?", metavar="NAME", help="print this bundled scene file")


def demo_arguments(sub: argparse.ArgumentParser) -> None:
    """Options of ``jampin demo``."""
    sub.add_argument(
        "--out",
        metavar="DIR",
        default="jampin-output",
        help="write CSV and PNG files into DIR (default: ./jampin-output; '' for none)",
    )
    progress_argument(sub)


COMMANDS: tuple[Command, ...] = (
    Command(
        "analyze",
        "the verdict at the scene's plan, with its proof",
        analyze_arguments,
        command_analyze,
    ),
    Command("sweep", "verdicts along one parameter of the scene", sweep_arguments, command_sweep),
    Command(
        "describe",
        "joints, roles, collision objects and contacts of a scene at its plan",
        describe_arguments,
        command_describe,
        description="joints (type, role, q, world position), collision objects and contact "
        "points of a scene at its plan: the names and places a scene file can use",
    ),
    Command("view", VIEW_HELP, view_arguments, command_view, description=VIEW_DESCRIPTION),
    Command(
        "trajectory",
        "verdict intervals along a trajectory file (CSV or .npz of t, q)",
        trajectory_arguments,
        command_trajectory,
    ),
    Command(
        "scenes",
        "list the bundled scene files, or print one",
        scenes_arguments,
        command_scenes,
        scene=False,
    ),
    Command(
        "demo",
        "the main job: every bundled scene along its sweep",
        demo_arguments,
        command_demo,
        scene=False,
    ),
)


def parser() -> argparse.ArgumentParser:
    """The argument parser of the ``jampin`` command: one subparser per entry of :data:`COMMANDS`."""
    codes = "\n".join(f"  {code}  {text}" for code, text in EXIT_CODES.items())
    main_parser = argparse.ArgumentParser(
        prog="jampin",
        description="Tell when quasistatic jamming is impossible. With no command: jampin demo.",
        epilog="SCENE is a TOML scene file or a bundled scene name (jampin scenes).\n"
        f"exit codes:\n{codes}",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    main_parser.add_argument("--version", action="version", version=f"jampin {__version__}")
    subparsers = main_parser.add_subparsers(dest="command", metavar="COMMAND")
    for command in COMMANDS:
        sub = subparsers.add_parser(
            command.name,
            help=command.help,
            description=command.description or command.help,
            epilog=f"exit codes:\n{codes}" if command.scene else None,
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        if command.scene:
            scene_arguments(sub)
        command.arguments(sub)
        sub.set_defaults(run=command.run)
    return main_parser


def _one_line_warning(message: Warning | str, *_details: object, **_options: object) -> None:
    """How the command shows a warning: one line on stderr."""
    print(f"jampin: warning: {message}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``jampin`` console script and ``python -m jampin``; returns the exit code."""
    restore = catch_interrupts() if threading.current_thread() is threading.main_thread() else None
    shown, warnings.showwarning = warnings.showwarning, _one_line_warning
    try:
        arguments = parser()
        args = arguments.parse_args(argv)
        words = list(sys.argv[1:] if argv is None else argv)
        if args.command is None:
            words = ["demo", *words]
            args = arguments.parse_args(words)
        args.argv = words
        if getattr(args, "out", None):  # before any work: a file, or a folder one cannot write in
            check_out_folder(args.out)
        return args.run(args)
    except (UsageError, JampinError) as error:
        print(f"jampin: error: {error}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:  # files are whole or absent (atomic writes); no traceback
        ending = "\n" if sys.stderr.isatty() else ""  # after a progress bar's line
        print(f"{ending}jampin: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # never "impossible" (0): the reader saw only part of the answer
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return EXIT_BROKEN_PIPE
    except Exception:
        if not was_interrupted():
            raise
        # The interrupt was lost inside a C callback (numba compiling) and left an object
        # half-built, whose next use raised (e.g. llvmlite's "no compiled object yet").
        print("jampin: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    finally:
        warnings.showwarning = shown
        if restore is not None and not running_as_command():  # an in-process caller gets its own back
            restore()  # (the command keeps its hook to the end: finalizers run at exit)


if __name__ == "__main__":
    sys.exit(main())
