"""JSON output of the ``jampin`` command: results and boundaries as plain data."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict

import numpy as np

from jampin import __version__
from jampin.analysis.result import JamResult
from jampin.files.scene_file import SceneFile
from jampin.plan.boundaries import Boundary, BoundarySearch
from jampin.plan.sweep import Sweep
from jampin.verdict import Verdict


def plain(value: object) -> object:
    """``value`` as JSON-ready data: arrays to lists, NaN and ±inf to None."""
    if isinstance(value, np.ndarray):
        return [plain(v) for v in value.tolist()]
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, Mapping):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (np.floating, float)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, Verdict):
        return value.value
    return value


def result_dict(result: JamResult, position_labels: Sequence[str]) -> dict[str, object]:
    """Everything in a :class:`JamResult`, as JSON-ready data (see docs/cli.md)."""
    matrix = result.jamming_matrix
    return plain(
        {
            "verdict": result.verdict,
            "verified": result.verify(),
            "failure": None if result.failure is None else asdict(result.failure),
            "margin": result.margin,
            "method": result.method,
            "solver_status": result.solver_status,
            "proof_value": result.proof_value,
            "witness": result.witness,
            "certificate": result.certificate,
            "jamming_matrix": None
            if matrix is None
            else {
                "values": matrix.values,
                "rows": matrix.rows,
                "columns": matrix.columns,
                "n_y": matrix.n_y,
                "row_scale": matrix.row_scale,
            },
            "contact_names": result.contact_names,
            "intensity_labels": result.intensity_labels,
            "intensities": result.intensities,
            "position_labels": position_labels,
            "jammed_joints": result.jammed_joints,
            "left_out": dict(result.left_out),
            "position_efforts": result.position_efforts,
            "velocity": result.velocity,
            "sliding_directions": result.sliding_directions,
            "conditioning": asdict(result.conditioning),
            "tolerances": asdict(result.tolerances),
            "undeclared_touching": result.undeclared_touching,
            "seconds": result.seconds,
        }
    )


def boundary_dict(boundary: Boundary) -> dict[str, object]:
    """A refined boundary as JSON-ready data."""
    return {
        "s": boundary.s,
        "lo": boundary.lo,
        "hi": boundary.hi,
        "from": boundary.left.value,
        "to": boundary.right.value,
        "from_condition": boundary.left_state.condition,
        "to_condition": boundary.right_state.condition,
        "cause": boundary.cause,
        "signals": list(boundary.signals),
    }


def sweep_dict(
    file: SceneFile,
    parameter: str,
    swept: Sweep,
    results: Sequence[JamResult],
    labels: Sequence[str],
    fixed: Mapping[str, float],
    search: BoundarySearch | None,
    code: int,
) -> object:
    """What ``jampin sweep --json`` prints: the sweep, its boundaries and every result."""
    return plain(
        {
            "jampin": __version__,
            "scene": file.name,
            "file": str(file.path),
            "parameter": parameter,
            "values": swept.s,
            "fixed": {k: v for k, v in fixed.items() if k != parameter},
            "verdicts": list(swept.verdicts),
            "margins": swept.margins,
            "changes": [{"between": [a, b], "from": f, "to": t} for a, b, f, t in swept.changes()],
            "boundaries": None if search is None else [boundary_dict(b) for b in search],
            "exit_code": code,
            "seconds": swept.seconds,
            "results": [result_dict(r, labels) for r in results],
        }
    )
