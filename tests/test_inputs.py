"""Errors from the API that are not jampin's become named jampin errors.

``v_plan="fast"`` used to raise ValueError, ``1j`` TypeError, ``contacts=None`` TypeError, a
NaN joint placement LinAlgError; a complex q was silently truncated and ``mu=True`` accepted
as 1. Each is now an :class:`~jampin.InputError` (or :class:`~jampin.ContactError`) naming
the argument, in the single and the batched paths.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest

from jampin import ContactError, InputError, JamAnalyzer, JampinError
from jampin.inputs import numeric_array
from jampin.scenes import block_in_palm
from jampin.scenes.block_in_palm import block_in_palm_contacts, block_in_palm_model

ROLES = {"finger_joint": "position"}


@pytest.fixture(scope="module")
def model() -> pin.Model:
    return block_in_palm_model(1.0, 2.0, 1.0, 1.0)


@pytest.fixture(scope="module")
def contacts():
    return block_in_palm_contacts(0.5, 1.0, 2.0)


@pytest.fixture(scope="module")
def analyzer(model, contacts) -> JamAnalyzer:
    return JamAnalyzer(model, contacts, ROLES, plane="xy")


@pytest.fixture(scope="module")
def point():
    return block_in_palm().plan(0.3)


@pytest.mark.parametrize("v_plan, what", [
    ("fast", "v_plan"), (1j, "v_plan"), ([True], "v_plan"), ({"finger_joint": "fast"}, r"v_plan\['finger_joint'\]"),
    ({"finger_joint": 1j}, r"v_plan\['finger_joint'\]"), ({"finger_joint": True}, r"v_plan\['finger_joint'\]"),
])
def test_v_plan_that_is_not_numbers(analyzer, point, v_plan, what):
    with pytest.raises(InputError, match=rf"^{what}: expected .*numbers, got"):
        analyzer.analyze(point.q, v_plan)


def test_complex_q_is_refused_not_truncated(analyzer, point):
    for q in (np.asarray(point.q, dtype=complex), [*point.q[:-1], complex(point.q[-1])]):
        with pytest.raises(InputError, match=r"^q: expected 5 numbers, got"):
            analyzer.analyze(q, point.v_plan)
    with pytest.raises(InputError, match=r"^q: expected numbers"):
        analyzer.analyze_batch(np.asarray([point.q], dtype=complex), np.array([[-1.0]]))


def test_batched_inputs_that_are_not_numbers(analyzer, point):
    qs = np.array([point.q])
    with pytest.raises(InputError, match=r"^v_plan: expected numbers, got 'fast'"):
        analyzer.analyze_batch(qs, "fast")
    with pytest.raises(InputError, match=r"^v_plan\['finger_joint'\]: expected numbers"):
        analyzer.analyze_batch(qs, {"finger_joint": "fast"})
    with pytest.raises(InputError, match=r"^tau: expected numbers"):
        analyzer.analyze_batch(qs, np.array([-1.0]), tau=[[0.0, 1j, 0.0]])
    with pytest.raises(InputError, match=r"^tau\['block_planar'\]: expected numbers"):
        analyzer.analyze(point.q, point.v_plan, tau={"block_planar": [0.0, 1j, 0.0]})


def test_plan_points_that_are_not_plan_points(analyzer, point):
    with pytest.raises(InputError, match=r"^points: expected a sequence, got None"):
        analyzer.analyze_points(None)
    with pytest.raises(InputError, match=r"^points\[1\]: expected a plan point"):
        analyzer.analyze_points([point, 1])


@pytest.mark.parametrize("contacts_value", [None, 1j, "contacts"])
def test_contacts_that_are_not_a_list(model, contacts_value):
    with pytest.raises(InputError, match=r"^contacts: expected a list of contact sources"):
        JamAnalyzer(model, contacts_value, ROLES, plane="xy")


@pytest.mark.parametrize("mu", [True, False, 1j, "0.5"])
def test_friction_that_is_not_a_number(model, contacts, mu):
    with pytest.raises(ContactError, match=r"contact 'left_palm': friction coefficient mu = .* is not a number"):
        JamAnalyzer(model, [replace(contacts[0], mu=mu), *contacts[1:]], ROLES, plane="xy")


def test_contact_vectors_that_are_not_numbers(model, contacts):
    with pytest.raises(InputError, match=r"contact 'left_palm' vertex: expected 3 numbers"):
        JamAnalyzer(model, [replace(contacts[0], vertex=(0.0, 1j, 0.0)), *contacts[1:]], ROLES, plane="xy")
    with pytest.raises(InputError, match=r"^plane: expected a unit vector"):
        JamAnalyzer(model, contacts, ROLES, plane=1j)


def test_a_nan_joint_placement_is_named(contacts):
    model = block_in_palm_model(1.0, 2.0, 1.0, 1.0)
    model.jointPlacements[2] = pin.SE3(np.eye(3), np.array([np.nan, 0.0, 0.0]))
    with pytest.raises(InputError, match=r"model joint 'finger_joint': its placement has NaN or infinite entries"):
        JamAnalyzer(model, contacts, ROLES, plane="xy")


def test_arguments_of_the_wrong_kind(model, contacts, analyzer, point):
    with pytest.raises(InputError, match=r"^model: expected a pinocchio.Model, got NoneType"):
        JamAnalyzer(None, contacts, ROLES)
    with pytest.raises(InputError, match=r"^tolerances: expected a jampin.Tolerances"):
        JamAnalyzer(model, contacts, ROLES, plane="xy", tolerances={"cone": 1e-9})
    with pytest.raises(InputError, match=r"^roles: expected a mapping"):
        JamAnalyzer(model, contacts, 1j, plane="xy")
    with pytest.raises(InputError, match=r"^jammed: expected a list of joint names, got 5"):
        analyzer.analyze(point.q, point.v_plan, jammed=5)


def test_numeric_array_refuses_what_would_be_converted_silently():
    for value in ("1.0", True, [1.0, True], 1 + 0j, [np.complex128(1.0)], np.array([True]), b"1", [[1.0], ["a"]]):
        with pytest.raises(JampinError):
            numeric_array(value, "x")
    assert numeric_array([1, 2.5, np.float32(3.0)], "x").dtype == float
