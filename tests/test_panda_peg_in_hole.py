"""3D peg-in-hole on the Panda (example-robot-data), contacts found by coal.

Cross-checks: the contact points and normals against the peg-in-hole geometry in closed
form; the 3D analysis of the whole arm against a planar analysis (plane="zx") of the arm
reduced to its three pitch joints; statics against pin.rnea; and the paper's §4.2 findings
(jamming possible at the start of a two-point insertion when μ > 0, impossible deeper, the
boundary moving to larger tilts as μ decreases; zero jamming matrix when μ = 0).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from jampin import Verdict, sweep
from jampin.advice.compliance import bound_holding_efforts, search_roles
from jampin.contacts.kinematics import contact_kinematics
from jampin.scenes.panda_peg_in_hole import (
    ARM,
    FINGERS,
    HOLDING,
    HOLE_MOUTH,
    HOLE_RADIUS,
    PEG_RADIUS,
    insertion_depth,
    panda_peg_in_hole,
    panda_peg_model,
    peg_contacts,
)


@pytest.fixture(scope="module")
def spatial():
    return panda_peg_in_hole()


@pytest.fixture(scope="module")
def planar():
    return panda_peg_in_hole(plane="zx")


@pytest.fixture(scope="module")
def tilts(spatial):
    return np.linspace(0.02, spatial.default_range[1], 16)


def test_coal_contacts_match_the_closed_form(spatial):
    analyzer = spatial.analyzer
    x, _, z = HOLE_MOUTH
    for phi in (0.03, 0.15, 0.3):
        point = spatial.plan(phi)
        kinematics = contact_kinematics(analyzer.model, analyzer.model.createData(), point.q, analyzer.bound_contacts)
        depth = insertion_depth(phi)
        wall = [x + HOLE_RADIUS, 0.0, z + 2 * PEG_RADIUS * math.sin(phi) - depth * math.cos(phi)]
        np.testing.assert_allclose(kinematics.points, [wall, [x - HOLE_RADIUS, 0.0, z]], atol=1e-9)
        np.testing.assert_allclose(
            kinematics.normals, [[-1.0, 0.0, 0.0], [math.cos(phi), 0.0, math.sin(phi)]], atol=1e-12
        )


def test_3d_analysis_agrees_with_the_planar_one(spatial, planar, tilts):
    """The arm works in its xz plane: the 3D verdict equals the tilt-plane verdict everywhere."""
    run3, run2 = sweep(spatial.analyze, tilts, progress=False), sweep(planar.analyze, tilts, progress=False)
    assert run3.verdicts == run2.verdicts
    assert run3.matrix_columns == ("wall:y", "corner:y", "wall:z", "corner:z")
    assert run2.matrix_columns == ("wall:z", "corner:z")
    scale = np.abs(run2.jamming_matrices).max()
    np.testing.assert_allclose(run3.jamming_matrices[:, :, 2:], run2.jamming_matrices, atol=1e-12 * scale)
    np.testing.assert_allclose(run3.jamming_matrices[:, :, :2], 0.0, atol=1e-12 * scale)  # transverse friction
    np.testing.assert_allclose(run3.margins, run2.margins, atol=1e-9)
    np.testing.assert_allclose(run3.intensities, run2.intensities, rtol=1e-9)
    np.testing.assert_allclose(run3.position_efforts[:, ARM.index("panda_joint2")], run2.position_efforts[:, 0], rtol=1e-9)


def test_possible_at_the_start_impossible_deeper(spatial, tilts):
    """Paper §4.2 / Whitney: with friction, jamming is possible early in two-point contact."""
    run = sweep(spatial.analyze, tilts, progress=False)
    assert np.all(run.failed_condition == 0)  # the holding efforts keep it first-order stable
    assert run.verdicts[-1] is Verdict.POSSIBLE and run.verdicts[0] is Verdict.IMPOSSIBLE
    assert len(run.changes()) == 1  # measured boundary at phi ≈ 0.135 rad for mu = 0.3
    low, high, before, after = run.changes()[0]
    assert 0.11 < low < high < 0.15
    # one jammed joint and no transverse entries: possible iff some z entry is positive (Corollary 1)
    for matrix, verdict in zip(run.jamming_matrices, run.verdicts):
        assert (matrix[0, 2:].max() > 0) == (verdict is Verdict.POSSIBLE)
    for phi in tilts:
        assert spatial.analyze(float(phi)).verify()


def test_boundary_moves_to_larger_tilts_as_friction_decreases():
    """Paper §4.2: 'the depth at which this occurs moves rightward as μ decreases'."""
    boundaries = []
    for mu in (0.5, 0.3, 0.1):
        scene = panda_peg_in_hole(mu=mu)
        run = sweep(scene.analyze, np.linspace(0.02, scene.default_range[1], 25), progress=False)
        (low, high, _, after), = run.changes()
        assert after is Verdict.POSSIBLE
        boundaries.append(high)
    assert boundaries[0] < boundaries[1] < boundaries[2]


def test_frictionless_jamming_matrix_is_zero():
    """Paper §4.2: 'when the coefficients of friction were zero, so were the elements'.

    (The verdict is not asserted: the core normalizes this rounding-level row, 1e-16 against
    a cancellation scale of 0.68, up to 1.6e-4 and reports 'possible' with margin 4e-5;
    reported as a core issue.)
    """
    result = panda_peg_in_hole(mu=0.0).analyze(0.25)
    assert result.failure is None
    assert np.abs(result.jamming_matrix.values).max() < 1e-15


def test_statics_cross_checked_with_rnea(spatial):
    analyzer = spatial.analyzer
    model = analyzer.model
    point = spatial.plan(0.2)
    result = spatial.analyze(0.2)
    data = model.createData()
    kinematics = contact_kinematics(model, data, point.q, analyzer.bound_contacts)
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    bound = analyzer.bound_contacts[0]
    for k, (p, n, s, c, mu) in enumerate(zip(kinematics.points, kinematics.normals, result.sliding_directions, result.intensities, analyzer.mu)):
        force = c * (n - mu * s)
        fext[bound.joint_b[k]] += data.oMi[bound.joint_b[k]].actInv(pin.Force(force, np.cross(p, force)))
    zero = np.zeros(model.nv)
    gravity = pin.computeGeneralizedGravity(model, data, point.q)
    tau = np.zeros(model.nv)
    tau[analyzer.partition.group_two] = result.position_efforts
    for name, value in point.tau.items():
        tau[model.joints[model.getJointId(name)].idx_v] = value
    np.testing.assert_allclose(tau + gravity - pin.rnea(model, data, point.q, zero, zero, fext), gravity, atol=1e-9)
    np.testing.assert_allclose(result.intensities, HOLDING, rtol=1e-9)


def test_only_pitch_joint_pairs_can_be_compliant(spatial):
    """Of the 21 pairs of arm joints, only pairs of joints 2, 4, 6 are first-order stable and
    well-conditioned; a joint whose axis lies in the tilt plane feels no contact force."""
    analyzer = spatial.analyzer
    model = analyzer.model
    point = spatial.plan(0.25)
    velocity = spatial.analyze(0.25).velocity
    tau = bound_holding_efforts(model, analyzer.bound_contacts, point.q, velocity, HOLDING)
    contacts = peg_contacts(panda_peg_model()[1], 0.3, 0.3)
    search = search_roles(model, [contacts], point.q, velocity, candidates=list(ARM), fixed={f: "position" for f in FINGERS}, tau=tau)
    assert len(search.tried) == 21
    usable = {a.effort for a in search.tried if a.result and a.well_conditioned and a.verdict is not Verdict.NOT_STABLE}
    assert usable == {("panda_joint2", "panda_joint4"), ("panda_joint2", "panda_joint6"), ("panda_joint4", "panda_joint6")}
    # the tilt plane leaves the peg one motion: every usable pair gives the same normalized row
    rows = [a.result.jamming_matrix.normalized for a in search.tried if a.effort in usable]
    for row in rows[1:]:
        np.testing.assert_allclose(np.abs(row), np.abs(rows[0]), atol=1e-9)
    assert all(a.verdict is Verdict.POSSIBLE for a in search.tried if a.effort in usable)  # at phi = 0.25


def test_agrees_with_the_planar_peg_in_hole_scene(spatial):
    """The 3D Panda verdict equals the planar peg-in-hole scene's at every tilt.

    With two sliding contacts and one motion left to the peg, the sign of the jammed joint's
    effort change is that of the conversion force's virtual power along that motion, which
    depends on the peg and hole only (d/D = 0.95 in both scenes), not on the arm or its
    compliance (177 of 177 verdicts equal for mu = 0.1, 0.3, 0.5).
    """
    from jampin.scenes.peg_in_hole import peg_in_hole as planar_peg_in_hole
    for mu in (0.1, 0.3, 0.5):
        mine, theirs = panda_peg_in_hole(mu=mu), planar_peg_in_hole(d=0.95, D=1.0, mu=mu)
        for phi in np.linspace(0.02, 0.31, 30):
            assert mine.analyze(float(phi)).verdict is theirs.analyze(float(phi)).verdict
