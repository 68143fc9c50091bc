"""find_boundaries: exact verdict boundaries along a plan."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from jampin import Verdict
from jampin.exceptions import NoSlipError
from jampin.plan.boundaries import State, find_boundaries
from jampin.plan.sweep import sweep
from jampin.scenes import PegGeometry, block_in_palm, peg_in_hole


def state_of(result):
    return State(result.verdict, result.failure.condition if result.failure else 0)


@pytest.fixture(scope="module")
def block():
    return block_in_palm()


@pytest.mark.parametrize(
    "lo, hi, samples",
    [
        (0.05, 1.5, 201),
        (0.05, 1.5, 30),
        (0.7, 0.8, 11),
        (0.3, 1.2, 7),
        (0.74, 0.76, 2),
        (0.6, 0.9, 4),
    ],
)
def test_block_boundary_is_three_quarters_from_any_bracket(block, lo, hi, samples):
    # (0.7, 0.8, 11) samples x = 0.75 exactly, where Phi_I is singular; the others straddle it.
    found = find_boundaries(block.analyze, lo, hi, tol=1e-9, samples=samples)
    assert len(found) == 1
    boundary = found[0]
    assert abs(boundary.s - 0.75) <= 1e-9
    assert boundary.hi - boundary.lo <= 2e-9
    assert boundary.left is Verdict.IMPOSSIBLE and boundary.right is Verdict.NOT_STABLE
    assert boundary.cause == "singular statics"


def test_bracket_ends_were_analysed_and_differ(block):
    found = find_boundaries(block.analyze, 0.05, 1.5, samples=40)
    for boundary in found:
        assert state_of(block.analyze(boundary.lo)) == boundary.left_state
        assert state_of(block.analyze(boundary.hi)) == boundary.right_state
        assert boundary.left_state != boundary.right_state
    regions = found.regions()
    assert regions[0][0] == 0.05 and regions[-1][1] == 1.5
    assert [r[2].verdict for r in regions] == [Verdict.IMPOSSIBLE, Verdict.NOT_STABLE]


def test_sign_change_without_state_change_is_bracketed(block):
    # Eq. (20): the right palm intensity is proportional to (1 - x); the block is not
    # first-order stable on both sides of x = 1, so this is a sign change, not a boundary.
    found = find_boundaries(block.analyze, 0.05, 1.5, samples=30)
    zeros = [c for c in found.sign_changes if c.label == "right_palm:n" and not c.state_changes]
    assert len(zeros) == 1
    assert abs(zeros[0].s - 1.0) <= 1e-9 and zeros[0].kind == "zero"
    assert all(abs(b.s - 1.0) > 1e-3 for b in found)


def wedging_tilt(geometry, mu_wall):
    """Tilt where the wall's friction-edge line passes through the hole corner: |y1| = mu D."""
    depth_below = lambda phi: (geometry.D * math.cos(phi) - geometry.d) / math.sin(phi)  # noqa: E731
    return brentq(
        lambda phi: depth_below(phi) - mu_wall * geometry.D, 1e-4, geometry.start_tilt - 1e-9
    )


@pytest.mark.parametrize("mu", [0.2, 0.4, (0.3, 0.1)])
def test_peg_zero_crossing_is_whitney_wedging_line(mu):
    scene = peg_in_hole(mu=mu)
    found = find_boundaries(scene.analyze, *scene.default_range, samples=60)
    first = found[0]
    assert first.left is Verdict.IMPOSSIBLE and first.cause == "jamming matrix"
    assert first.signals == ("peg_y/corner:z",)
    mu_wall = mu[0] if isinstance(mu, tuple) else mu
    expected = wedging_tilt(PegGeometry(0.95, 1.0, 0.25, 2.0), mu_wall)
    assert abs(first.s - expected) <= 1e-8
    assert found[-1].right is Verdict.POSSIBLE


def edge_lines_offset(geometry, mu, phi):
    """x of the intersection of the two applicable cone-edge lines minus x of the compliance centre.

    Phi_I (columns: x force and moment about the compliance centre of each edge force) is
    singular exactly when a combination of the two edge forces is a pure y force through the
    compliance centre, i.e. when this offset is zero.
    """
    points = geometry.points(phi)
    wall, corner, axis, right = points["wall"], points["corner"], points["axis"], points["right"]
    wall_edge = np.array([-1.0, mu])
    corner_edge = right + mu * axis
    t = np.linalg.solve(np.column_stack([wall_edge, -corner_edge]), corner - wall)
    return (wall + t[0] * wall_edge)[0] - points["compliance"][0]


def test_peg_with_high_compliance_centre_has_both_kinds():
    geometry = PegGeometry(0.95, 1.0, 2.0, 2.0)
    scene = peg_in_hole(mu=0.3, compliance_height=2.0)
    found = find_boundaries(scene.analyze, *scene.default_range, samples=120)
    causes = {b.cause for b in found}
    assert {"jamming matrix", "singular statics", "singular kinematics"} <= causes
    pole = next(b for b in found if b.cause == "singular statics")
    assert abs(edge_lines_offset(geometry, 0.3, pole.s)) < 1e-7
    before, after = (edge_lines_offset(geometry, 0.3, pole.s + d) for d in (-1e-3, 1e-3))
    assert before * after < 0
    crossing = next(b for b in found if b.cause == "jamming matrix")
    assert abs(crossing.s - wedging_tilt(geometry, 0.3)) <= 1e-8
    # A_I is singular where the compliance centre (whose vertical speed the plan fixes) is
    # straight above the peg's instantaneous centre of rotation, the meeting point of the two
    # contact normals: y = y1 through the wall contact, and the peg's normal through the corner.
    kinematic = next(b for b in found if b.cause == "singular kinematics")
    points = geometry.points(kinematic.s)
    along = points["wall"][1] / points["right"][1]
    centre_of_rotation = points["corner"] + along * points["right"]
    assert abs(centre_of_rotation[0] - points["compliance"][0]) < 1e-7


def test_window_between_two_samples_with_equal_states_is_found():
    # Between 0.15 and 0.317 the two-point peg (compliance centre high) is possible at both
    # ends but not stable in between; the wall element changes sign once (through the pole),
    # which points the search at the window although only the two end points are sampled.
    scene = peg_in_hole(mu=0.3, compliance_height=2.0)
    lo, hi = 0.15, scene.default_range[1]
    coarse = find_boundaries(scene.analyze, lo, hi, samples=2)
    fine = find_boundaries(scene.analyze, lo, hi, samples=200)
    assert coarse.samples.verdicts[0] == coarse.samples.verdicts[-1] == Verdict.POSSIBLE
    assert len(fine) >= 2
    assert [round(b.s, 8) for b in coarse] == [round(b.s, 8) for b in fine]


def test_spacing_and_bad_arguments(block):
    found = find_boundaries(block.analyze, 0.1, 0.5, samples=5, refine=False)
    assert found.spacing == pytest.approx(0.1)
    assert len(found) == 0 and found.regions()[0][2].verdict is Verdict.IMPOSSIBLE
    with pytest.raises(ValueError, match="lo < hi"):
        find_boundaries(block.analyze, 1.0, 0.5)
    with pytest.raises(ValueError, match="samples"):
        find_boundaries(block.analyze, 0.1, 0.5, samples=1)
    with pytest.raises(RuntimeError, match="max_evaluations"):
        find_boundaries(block.analyze, 0.05, 1.5, samples=10, max_evaluations=12)


def test_an_error_of_analyze_says_where_it_happened():
    # At the very start tilt the peg turns about the hole's corner: the corner does not slip.
    scene = peg_in_hole()
    start = PegGeometry(0.95, 1.0, 0.25, 2.0).start_tilt
    with pytest.raises(NoSlipError, match="corner") as caught:
        find_boundaries(scene.analyze, 0.2, start, samples=5)
    assert any("find_boundaries" in note for note in caught.value.__notes__)


def test_the_refinement_budget_follows_the_brackets_not_the_samples(block):
    """25,001 samples (the old fixed budget was 20,000 analyses in all): refined all the same.

    The samples' sweep is given (``initial``), so only the refinement analyses run.
    """
    grid = np.linspace(0.05, 1.5, 25_001)
    initial = sweep(block, grid, progress=False)
    found = find_boundaries(block.analyze, 0.05, 1.5, samples=len(grid), initial=initial)
    assert [round(b.s, 8) for b in found] == [0.75]
    assert len(grid) < found.evaluations < len(grid) + 200
    with pytest.raises(ValueError, match="initial"):
        find_boundaries(block.analyze, 0.05, 1.4, samples=len(grid), initial=initial)


def search_outcome(found):
    return (found.evaluations, [(b.lo, b.hi, b.left_state, b.right_state, b.cause, b.signals)
                                for b in found], found.sign_changes)


@pytest.mark.parametrize("scene, lo, hi, samples", [
    ("block", 0.05, 1.5, 301), ("peg", 0.02, 0.3, 121), ("stacked", 0.0, 0.1, 61)])
def test_the_samples_read_in_blocks_give_the_search_read_at_once(scene, lo, hi, samples, monkeypatch):
    """Blocks of 5 samples put many block seams among brackets, dips and peaks."""
    from jampin.files.scene_file import bundled_files
    from jampin.files.scene_file_sweep import SceneFileSweep
    from jampin.plan import boundary_scan

    path = bundled_files()[{"block": "block_in_palm", "peg": "peg_in_hole", "stacked": "stacked_boxes"}[scene]]
    function = SceneFileSweep(path.resolve(), {"block": "x", "peg": "phi", "stacked": "s"}[scene], {})
    initial = sweep(function, np.linspace(lo, hi, samples), progress=False)
    whole = find_boundaries(function, lo, hi, samples=samples, initial=initial, tol=1e-7)
    monkeypatch.setattr(boundary_scan, "BLOCK", 5)
    blocks = find_boundaries(function, lo, hi, samples=samples, initial=initial, tol=1e-7)
    assert search_outcome(blocks) == search_outcome(whole)
    assert whole.evaluations > samples  # something was refined


def test_the_search_keeps_a_few_samples_not_one_object_per_sample(block):
    """The memory of the refinement follows the brackets: 100,000 samples, well under 20 MB
    (a probe per sample took about 0.5 kB each, 53 MB here; now ~10 MB, mostly one batch of midpoints)."""
    import tracemalloc

    grid = np.linspace(0.05, 1.5, 100_000)
    initial = sweep(block, grid, progress=False)
    tracemalloc.start()
    found = find_boundaries(block.analyze, 0.05, 1.5, samples=len(grid), initial=initial)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert [round(b.s, 8) for b in found] == [0.75]
    assert peak < 20e6, peak


def test_extra_points_are_evaluated_once_and_only_inside_and_off_the_grid(block):
    grid = np.linspace(0.05, 1.5, 21)
    calls = []

    def analyze(s):
        calls.append(s)
        return block.analyze(s)

    plain = find_boundaries(block.analyze, 0.05, 1.5, samples=21, points=[0.7, 0.76])
    found = find_boundaries(analyze, 0.05, 1.5, samples=21,
                            points=[float(grid[3]), 0.76, 0.7, 2.0, 0.7, 0.05])
    assert search_outcome(found) == search_outcome(plain)
    assert calls[21:23] == [0.7, 0.76]  # after the samples, before the refinement
    assert calls.count(float(grid[3])) == 1 and 2.0 not in calls
    assert [round(b.s, 8) for b in found] == [0.75]
