"""The paper's peg-in-hole study (§4.2) as a bundled planar scene."""

import math

import numpy as np
import pinocchio as pin
import pytest

import jampin
from jampin import Verdict
from jampin.exceptions import InputError
from jampin.plan.boundaries import find_boundaries
from jampin.robots.bundled_urdf import urdf_path
from jampin.scenes import PegGeometry, peg_in_hole

MUS = (0.1, 0.2, 0.3, 0.6)
GEOMETRY = PegGeometry(0.95, 1.0, 0.25, 2.0)  # the scene's defaults


def test_urdf_is_bundled_with_the_three_joints():
    model = pin.buildModelFromUrdf(str(urdf_path("peg_in_hole.urdf")))
    assert list(model.names)[1:] == ["peg_x", "peg_y", "peg_rotation"]
    assert model.existFrame("peg")


@pytest.mark.parametrize("phi", [0.03, 0.1, 0.2, 0.3])
def test_geometry_follows_whitney_relation_through_pinocchio(phi):
    scene = peg_in_hole()
    model = scene.analyzer.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, scene.plan(phi).q)
    peg = data.oMf[model.getFrameId("peg")]
    d, D, h = GEOMETRY.d, GEOMETRY.D, GEOMETRY.compliance_height
    depth = GEOMETRY.depth(phi)
    assert depth * math.sin(phi) + d * math.cos(phi) == pytest.approx(D, rel=1e-12)
    assert peg.act(np.array([d / 2, -h, 0.0]))[0] == pytest.approx(D / 2, abs=1e-12)  # contact 1
    corner_in_peg = peg.actInv(np.array([-D / 2, 0.0, 0.0]))
    np.testing.assert_allclose(corner_in_peg[:2], [-d / 2, depth - h], atol=1e-12)  # contact 2
    assert GEOMETRY.tilt_at_depth(depth) == pytest.approx(phi, abs=1e-12)


def test_zero_friction_gives_a_zero_jamming_matrix():
    scene = peg_in_hole(mu=0.0)
    for phi in np.linspace(*scene.default_range, 15):
        matrix = scene.analyze(phi).jamming_matrix
        # rounding only: with mu = 0.1 the elements are 0.02 to 0.6 (test below)
        assert np.max(np.abs(matrix.values)) < 1e-14


def test_zero_friction_is_impossible_everywhere():
    scene = peg_in_hole(mu=0.0)
    verdicts = {scene.analyze(phi).verdict for phi in np.linspace(*scene.default_range, 40)}
    assert verdicts == {Verdict.IMPOSSIBLE}


@pytest.mark.parametrize("mu", MUS + ((0.2, 0.4), (0.4, 0.1)))
def test_some_element_is_positive_at_the_start_of_insertion(mu):
    scene = peg_in_hole(mu=mu)
    result = scene.analyze(scene.default_range[1])
    assert np.max(result.jamming_matrix.values) > 0.0
    if result.failure is None:
        assert result.verdict is Verdict.POSSIBLE and result.verify()
    else:
        # mu_wall well above mu_corner moves the tilt where Phi_I is singular into the range
        # (the default efforts then hold the peg on one side of it only, docs/theory.md §4 and §7)
        assert mu == (0.4, 0.1) and result.failure.condition == 3


@pytest.mark.parametrize("mu", MUS)
def test_elements_turn_negative_with_depth(mu):
    scene = peg_in_hole(mu=mu)
    deep = scene.analyze(scene.default_range[0])
    assert np.all(deep.jamming_matrix.values < 0.0)
    assert deep.verdict is Verdict.IMPOSSIBLE and deep.verify()


def test_depth_of_impossibility_moves_to_larger_tilt_as_friction_decreases():
    tilts = []
    for mu in MUS:
        scene = peg_in_hole(mu=mu)
        found = find_boundaries(scene.analyze, *scene.default_range, samples=40)
        first = found[0]
        assert first.left is Verdict.IMPOSSIBLE
        assert all(
            b.left is not Verdict.POSSIBLE or b.right is not Verdict.IMPOSSIBLE for b in found
        )
        tilts.append(first.s)
    assert all(a > b for a, b in zip(tilts, tilts[1:])), tilts


@pytest.mark.parametrize("mu", MUS)
def test_defaults_are_first_order_stable_over_the_range(mu):
    scene = peg_in_hole(mu=mu)
    swept = jampin.sweep(scene.analyze, np.linspace(*scene.default_range, 60), progress=False)
    assert Verdict.NOT_STABLE not in swept.verdicts
    assert np.all(swept.intensities > 0.0)


def test_efforts_and_compliance_height_leave_the_crossing_alone():
    # Efforts never change M (docs/theory.md §4 and §7); the zero of the corner element is where the wall's
    # friction-edge line passes through the hole corner, which involves no compliance centre.
    phi = 0.2
    base = peg_in_hole(mu=0.3).analyze(phi).jamming_matrix.values
    pushed = peg_in_hole(mu=0.3, moment=3.0, force_x=0.5).analyze(phi).jamming_matrix.values
    np.testing.assert_allclose(pushed, base, rtol=1e-12)
    crossings = []
    for height in (0.1, 0.25, 0.4):
        scene = peg_in_hole(mu=0.3, compliance_height=height)
        crossings.append(find_boundaries(scene.analyze, *scene.default_range, samples=30)[0].s)
    assert max(crossings) - min(crossings) < 1e-8


def test_compliance_height_changes_the_matrix_but_not_the_corner_zero():
    """h changes X·M; it does not move the corner element's zero crossing φ*.

    Both elements are −det[Φ₁ Φ₂ Z_k] / det Φ_I. The numerator, a 3×3 determinant of planar
    wrenches, is the same about any reference point, so it does not involve the compliance
    centre; det Φ_I (moments about the compliance centre) does. So h scales the whole row by
    one factor per tilt, of either sign, and leaves only the zeros of the numerators in place.

    The values at φ = 0.2, μ = 0.3 were measured on this scene with
    ``peg_in_hole(mu=0.3, compliance_height=h).analyze(0.2).jamming_matrix.values``
    (columns wall:z, corner:z): h = 0 gives [−1.38353021, 0.32544041] and h = 2 gives
    [12.07347521, −2.83997898] (det Φ_I has changed sign between them, at φ = 0.189265 for
    h = 2). φ* = 0.136212 for every h (docs/plan.md's table, μ = 0.3).
    """
    phi = 0.2
    low = peg_in_hole(mu=0.3, compliance_height=0.0).analyze(phi).jamming_matrix
    high = peg_in_hole(mu=0.3, compliance_height=2.0).analyze(phi).jamming_matrix
    assert low.columns == high.columns == ("wall:z", "corner:z")
    np.testing.assert_allclose(low.values, [[-1.38353021, 0.32544041]], rtol=1e-6)
    np.testing.assert_allclose(high.values, [[12.07347521, -2.83997898]], rtol=1e-6)
    factor = high.values / low.values  # one factor for both elements: the numerators are h-free
    assert factor[0, 0] < 0.0 and factor[0, 1] == pytest.approx(factor[0, 0], rel=1e-9)

    crossings = []
    for height in (0.0, 0.25, 2.0):
        scene = peg_in_hole(mu=0.3, compliance_height=height)
        first = find_boundaries(scene.analyze, *scene.default_range, samples=30)[0]
        assert first.cause == "jamming matrix" and first.signals == ("peg_y/corner:z",)
        crossings.append(first.s)
    assert max(crossings) - min(crossings) < 1e-8
    assert crossings[0] == pytest.approx(0.136212, abs=1e-6)


def test_bad_arguments():
    with pytest.raises(InputError, match="smaller than hole width"):
        peg_in_hole(d=1.0, D=1.0)
    with pytest.raises(InputError, match="mu"):
        peg_in_hole(mu=(0.1, 0.2, 0.3))
    with pytest.raises(InputError, match="two-point contact range"):
        peg_in_hole().plan(0.5)
