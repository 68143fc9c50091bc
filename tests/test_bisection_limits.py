"""Bisections at the float resolution, and the tolerances and path values they refuse.

The block-in-palm push of tests/test_trajectory.py (the block from x = 0.3 to 1.0 in 1 s,
jamming impossible until x = 3/4 at t* = 0.45/0.7 s) replayed on Unix timestamps, where floats
are 2.4e-7 s apart and the default tol = 1e-9 s cannot be met, and on (0, 1) with tol = 1e-300.
Before, both re-evaluated a midpoint equal to an endpoint until 100,000 evaluations (~an hour).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from jampin import InputError, Verdict, check_trajectory, find_boundaries
from jampin.plan.friction import critical_friction
from jampin.plan.report import plan_report
from jampin.scenes import block_in_palm
from jampin.tolerances import beside, bracket_open
from jampin.trajectory.path import STEP_SPACINGS

T_STAR = 0.45 / 0.7  # x(t*) = 3/4
EPOCH = 1.7e9  # a Unix timestamp [s]: float spacing 2.4e-7 s
GRID = 101 * 3  # the default grid, each point with its two difference neighbours


@pytest.fixture(scope="module")
def scene():
    return block_in_palm()


class CountedPush:
    """The push ``q(t)`` starting at ``t0``, counting its evaluations."""

    def __init__(self, t0: float = 0.0, value=None) -> None:
        self.t0, self.calls, self.value = t0, 0, value

    def __call__(self, t: float) -> np.ndarray:
        self.calls += 1
        x = 0.3 + 0.7 * (t - self.t0)
        q = np.array([x, 0.0, 1.0, 0.0, math.atan2(1.0, x)])
        return q if self.value is None or abs(t - self.t0 - 0.5) > 1e-12 else self.value


def check_gaps(report, t0: float, verdicts: list[Verdict], width: float) -> None:
    """Intervals with ``verdicts`` over [t0, t0 + 1], each change in a gap of ``width`` (one
    float spacing) within that spacing + 1e-10 s of t*."""
    assert [i.verdict for i in report.intervals] == verdicts
    assert report.intervals[0].start == t0 and report.intervals[-1].end == t0 + 1.0
    for before, after in zip(report.intervals, report.intervals[1:]):
        assert after.start - before.end == width
        assert abs(after.start - (t0 + T_STAR)) <= width + 1e-10
    assert report.resolution == width


def test_unix_timestamps_stop_at_the_float_spacing(scene):
    path = CountedPush(EPOCH)
    report = check_trajectory(scene.analyzer, path, t_range=(EPOCH, EPOCH + 1.0))
    spacing = float(np.spacing(EPOCH))
    check_gaps(report, EPOCH, [Verdict.IMPOSSIBLE, Verdict.NOT_STABLE], spacing)
    first, second = report.intervals
    assert first.end <= EPOCH + T_STAR <= second.start  # t* rounded to the time axis lies in the gap
    assert report.tol == 1e-9 and report.resolution > report.tol
    bisections = len(report.times) - 101
    assert bisections <= math.ceil(math.log2(0.01 / spacing)) + 1  # one bracket, halved down to one float
    assert path.calls == 3 * len(report.times)  # q(t) and its two difference neighbours, nothing more
    assert "the float resolution there" in report.explain()


def test_tol_below_any_resolution_on_0_1(scene):
    path = CountedPush()
    report = check_trajectory(scene.analyzer, path, t_range=(0.0, 1.0), tol=1e-300)
    spacing = float(np.spacing(T_STAR))
    # at this resolution Φ_I is singular up to rounding over ~1.4e-12 s before t*: undetermined there
    check_gaps(report, 0.0, [Verdict.IMPOSSIBLE, Verdict.UNDETERMINED, Verdict.NOT_STABLE], spacing)
    assert len(report.times) - 101 <= 2 * (math.ceil(math.log2(0.01 / spacing)) + 1)  # two brackets
    assert path.calls == 3 * len(report.times)


def test_a_coarse_time_axis_keeps_exact_velocities(scene):
    """At t ~ 1.7e9 the difference steps are the ones actually taken: the block moves at 0.7 m/s."""
    report = check_trajectory(scene.analyzer, CountedPush(EPOCH), t_range=(EPOCH, EPOCH + 1.0), tol=1e-3)
    np.testing.assert_allclose(report.velocities[:, 0], 0.7, rtol=1e-9)
    with pytest.raises(InputError, match=r"t_range.*representable times"):
        check_trajectory(scene.analyzer, CountedPush(EPOCH), t_range=(EPOCH, EPOCH + STEP_SPACINGS * 2.4e-7))


@pytest.mark.parametrize("tol", [True, False, 0, 0.0, -1e-9, math.nan, math.inf, 1j, "1e-9", None])
def test_bad_tol_is_refused_before_any_analysis(scene, tol):
    path = CountedPush()
    with pytest.raises(InputError, match=r"^tol: "):
        check_trajectory(scene.analyzer, path, t_range=(0.0, 1.0), tol=tol)
    assert path.calls == 0
    calls = []
    with pytest.raises(InputError, match=r"^tol: "):
        find_boundaries(lambda s: calls.append(s) or scene.analyze(s), 0.3, 1.0, tol=tol)
    with pytest.raises(InputError, match=r"^tol: "):
        critical_friction(scene.analyzer, scene.plan(0.5), tol=tol)
    with pytest.raises(InputError, match=r"^tol: "):
        plan_report(scene, tol=tol)
    assert calls == []


@pytest.mark.parametrize(
    "value, shown",
    [
        (np.array([0.65, 0.0, 1.0, 0.0, 1j]), r"\+1\.j"),
        ([0.65, 0.0, 1.0, 0.0, 0.99 + 0j], r"0\.99\+0j"),
        ([0.65, True, 1.0, 0.0, 0.99], "True"),
        (["0.65", "0", "1", "0", "0.99"], "'0.65'"),
    ],
)
def test_a_path_returning_non_real_values_is_refused_naming_the_time(scene, value, shown):
    with pytest.raises(InputError, match=rf"trajectory: the path returned .*{shown}.* at t = 0\.5 s"):
        check_trajectory(scene.analyzer, CountedPush(value=value), t_range=(0.0, 1.0))


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_a_path_returning_non_finite_values_is_refused_naming_the_time(scene, bad):
    value = np.array([0.65, 0.0, 1.0, 0.0, bad])
    with pytest.raises(InputError, match=r"t = 0\.5 s contains NaN or infinite"):
        check_trajectory(scene.analyzer, CountedPush(value=value), t_range=(0.0, 1.0))


def test_boundaries_stop_at_the_float_spacing(scene):
    """find_boundaries along the push shifted to s ~ 1e9 (x = s - 1e9), default tol: the boundary
    at x = 3/4 is bracketed by neighbouring floats in a bounded number of analyses. s = 1e9 + 3/4
    is a float, Φ_I is singular there (a third state), and the two brackets around it are joined
    into one two spacings wide."""
    offset = 1e9
    search = find_boundaries(lambda s: scene.analyze(s - offset), offset + 0.3, offset + 1.0, samples=21, refine=False)
    spacing = float(np.spacing(offset))
    changes = [(b.lo, b.hi) for b in search]
    assert len(changes) == 1 and changes[0][1] - changes[0][0] == 2 * spacing
    assert changes[0][0] <= offset + 0.75 <= changes[0][1]
    assert search.evaluations <= 21 + 2 * (math.ceil(math.log2(0.035 / spacing)) + 1)


def test_bracket_helpers_at_the_resolution():
    assert bracket_open(0.0, 1.0, 1e-9) and not bracket_open(0.0, 1.0, 1.0)
    assert not bracket_open(EPOCH, np.nextafter(EPOCH, np.inf), 1e-300)
    assert bool(bracket_open(EPOCH, EPOCH + 2 * np.spacing(EPOCH), 1e-300))
    below, above = beside(EPOCH, 1e-9)
    assert below == np.nextafter(EPOCH, -np.inf) and above == np.nextafter(EPOCH, np.inf)
    assert beside(0.5, 1e-3) == (0.499, 0.501)
