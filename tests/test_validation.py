"""Every input path is validated, and the error names the offending item.

Each test feeds one malformed input to the real block-in-palm model (or a small
model built in code) and checks the exception type and that its message names
the item at fault and, where there is a finite set of valid choices, lists them.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest

from jampin import (
    Contact,
    ContactError,
    InputError,
    JamAnalyzer,
    JampinError,
    Tolerances,
    VertexFaceContact,
)
from jampin.exceptions import NoSlipError, PlanarSystemError, RoleError, UnknownNameError
from jampin.inputs import numeric_array
from jampin.robots.bundled_urdf import urdf_path
from jampin.scenes import block_in_palm
from jampin.scenes.block_in_palm import block_in_palm_contacts, block_in_palm_model

ROLES = {"finger_joint": "position"}


@pytest.fixture(scope="module")
def model() -> pin.Model:
    return block_in_palm_model(1.0, 2.0, 1.0, 1.0)


@pytest.fixture(scope="module")
def contacts() -> list[VertexFaceContact]:
    return block_in_palm_contacts(0.5, 1.0, 2.0)


@pytest.fixture(scope="module")
def analyzer(model, contacts) -> JamAnalyzer:
    return JamAnalyzer(model, contacts, ROLES, plane="xy")


@pytest.fixture(scope="module")
def point():
    return block_in_palm().plan(0.3)


def palm_contact(**changes) -> VertexFaceContact:
    fields = dict(
        name="bad", vertex_body="block", vertex=(0.0, 0.0, 0.0), face_body="universe",
        face_normal=(0.0, 1.0, 0.0), mode="sliding", mu=0.5,
    )
    fields.update(changes)
    return VertexFaceContact(**fields)


def with_first(contacts, replacement):
    return [replacement] + list(contacts[1:])


# --- names ---------------------------------------------------------------------------------------


def test_unknown_body_lists_every_frame_and_joint(model, contacts):
    with pytest.raises(UnknownNameError, match=r"unknown frame or joint 'blok' in contact 'bad'; valid names are: block, block_planar, finger, finger_joint, universe, world") as error:
        JamAnalyzer(model, with_first(contacts, palm_contact(vertex_body="blok")), ROLES, plane="xy")
    assert error.value.name == "blok" and "finger_joint" in error.value.valid


def test_unknown_face_body_in_a_fixed_contact(model, contacts):
    bad = Contact("bad", "palm_link", "block", (0.3, 0.0, 0.0), (0.0, 1.0, 0.0), "sliding", 0.5)
    with pytest.raises(UnknownNameError, match=r"'palm_link' in contact 'bad'; valid names are: .*block_planar"):
        JamAnalyzer(model, with_first(contacts, bad), ROLES, plane="xy")


def test_unknown_joint_in_roles_lists_joints_with_velocity(model, contacts):
    with pytest.raises(UnknownNameError, match=r"unknown joint with velocity coordinates 'fingr' in roles; valid names are: block_planar, finger_joint"):
        JamAnalyzer(model, contacts, {"fingr": "position"}, plane="xy")


def test_invalid_role_lists_the_roles(model, contacts):
    with pytest.raises(RoleError, match=r"joint 'finger_joint': role 'positon' is not one of \['passive', 'effort', 'position'\]"):
        JamAnalyzer(model, contacts, {"finger_joint": "positon"}, plane="xy")


def test_missing_role_names_the_joint(model, contacts):
    with pytest.raises(RoleError, match=r"no role given for: finger_joint"):
        JamAnalyzer(model, contacts, {}, plane="xy")


def test_no_position_controlled_joint(model, contacts):
    with pytest.raises(RoleError, match=r"no joint is position-controlled.*finger_joint=effort.*make at least one joint 'position'"):
        JamAnalyzer(model, contacts, {"finger_joint": "effort"}, plane="xy")


def test_unknown_joint_in_v_plan(analyzer, point):
    with pytest.raises(UnknownNameError, match=r"unknown position-controlled joint 'fingerjoint' in v_plan; valid names are: finger_joint"):
        analyzer.analyze(point.q, {"fingerjoint": -1.0})


def test_passive_joint_in_v_plan(analyzer, point):
    with pytest.raises(UnknownNameError, match=r"'block_planar' in v_plan; valid names are: finger_joint"):
        analyzer.analyze(point.q, {"finger_joint": -1.0, "block_planar": [0.0, 0.0, 0.0]})


def test_position_joint_in_tau(analyzer, point):
    with pytest.raises(UnknownNameError, match=r"unknown passive or effort joint 'finger_joint' in tau; valid names are: block_planar"):
        analyzer.analyze(point.q, point.v_plan, tau={"finger_joint": 1.0})


def test_unknown_jammed_joint(analyzer, point):
    with pytest.raises(UnknownNameError, match=r"unknown position-controlled joint 'fingr' in jammed; valid names are: finger_joint"):
        analyzer.analyze(point.q, point.v_plan, jammed=["fingr"])


def test_unknown_bundled_urdf_lists_the_bundled_ones():
    with pytest.raises(FileNotFoundError, match=r"no bundled URDF 'nope.urdf'; bundled: \[.*'block_in_palm.urdf'"):
        urdf_path("nope.urdf")


def test_duplicate_contact_names(model, contacts):
    with pytest.raises(InputError, match=r"contacts: contact names must be unique; repeated: \['left_palm'\]"):
        JamAnalyzer(model, [contacts[0], contacts[0], contacts[2]], ROLES, plane="xy")


# --- sizes, NaN and infinities -------------------------------------------------------------------


@pytest.mark.parametrize("bad", [np.zeros(3), np.zeros(6), np.zeros((5, 1))])
def test_q_of_the_wrong_size(analyzer, point, bad):
    with pytest.raises(InputError, match=r"q: expected shape \(5,\), got"):
        analyzer.analyze(bad, point.v_plan)


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_q_with_nan_or_inf(analyzer, point, value):
    q = point.q.copy()
    q[0] = value
    with pytest.raises(InputError, match=r"q: contains NaN or infinite values"):
        analyzer.analyze(q, point.v_plan)


def test_q_not_normalized(analyzer, point):
    q = point.q.copy()
    q[2] = 2.0  # cos of the planar joint
    with pytest.raises(InputError, match=r"q: is not normalized"):
        analyzer.analyze(q, point.v_plan)


def test_v_plan_array_of_the_wrong_size(analyzer, point):
    with pytest.raises(InputError, match=r"v_plan: expected shape \(1,\), got \(2,\)"):
        analyzer.analyze(point.q, [1.0, 2.0])


@pytest.mark.parametrize("value", [np.nan, np.inf])
def test_v_plan_with_nan_or_inf_names_the_joint(analyzer, point, value):
    with pytest.raises(InputError, match=r"v_plan\['finger_joint'\]: contains NaN or infinite values"):
        analyzer.analyze(point.q, {"finger_joint": value})


def test_v_plan_missing_a_position_joint(analyzer, point):
    with pytest.raises(InputError, match=r"v_plan: no planned velocity for position-controlled joints \['finger_joint'\]"):
        analyzer.analyze(point.q, {})


def test_tau_array_of_the_wrong_size(analyzer, point):
    with pytest.raises(InputError, match=r"tau: expected shape \(3,\), got \(1,\)"):
        analyzer.analyze(point.q, point.v_plan, tau=[1.0])


def test_tau_with_inf_names_the_joint(analyzer, point):
    with pytest.raises(InputError, match=r"tau\['block_planar'\]: contains NaN or infinite values"):
        analyzer.analyze(point.q, point.v_plan, tau={"block_planar": [0.0, np.inf, 0.0]})


def test_tau_of_the_wrong_size_for_its_joint(analyzer, point):
    with pytest.raises(InputError, match=r"tau\['block_planar'\]: expected shape \(3,\), got \(2,\)"):
        analyzer.analyze(point.q, point.v_plan, tau={"block_planar": [0.0, 0.0]})


@pytest.mark.parametrize(
    "field, value, message",
    [
        ("vertex", (0.0, np.nan, 0.0), r"contact 'bad' vertex: contains NaN or infinite values"),
        ("vertex", (0.0, 0.0), r"contact 'bad' vertex: expected shape \(3,\), got \(2,\)"),
        ("vertex", "abc", r"contact 'bad' vertex: expected 3 numbers, got 'abc'"),
        ("face_normal", (0.0, 1.0), r"contact 'bad' face normal: expected shape \(3,\)"),
        ("face_normal", (0.0, np.inf, 0.0), r"contact 'bad' face normal: contains NaN or infinite"),
        ("face_point", (np.nan, 0.0, 0.0), r"contact 'bad' face point: contains NaN or infinite"),
    ],
)
def test_contact_vectors_are_checked(model, contacts, field, value, message):
    with pytest.raises(InputError, match=message):
        JamAnalyzer(model, with_first(contacts, palm_contact(**{field: value})), ROLES, plane="xy")


def test_fixed_contact_point_is_checked(model, contacts):
    bad = Contact("bad", "universe", "block", (0.3, np.nan, 0.0), (0.0, 1.0, 0.0), "sliding", 0.5)
    with pytest.raises(InputError, match=r"contact 'bad' point: contains NaN or infinite values"):
        JamAnalyzer(model, with_first(contacts, bad), ROLES, plane="xy")


# --- friction, normals, modes, bodies ------------------------------------------------------------


@pytest.mark.parametrize("mu", [-0.5, -1e-300, np.nan, np.inf])
def test_bad_friction_coefficient(model, contacts, mu):
    with pytest.raises(ContactError, match=r"contact 'bad': friction coefficient mu = .* must be finite and >= 0") as error:
        JamAnalyzer(model, with_first(contacts, palm_contact(mu=mu)), ROLES, plane="xy")
    assert error.value.contact == "bad"


def test_friction_coefficient_that_is_not_a_number(model, contacts):
    with pytest.raises(ContactError, match=r"contact 'bad': friction coefficient mu = 'high' is not a number"):
        JamAnalyzer(model, with_first(contacts, palm_contact(mu="high")), ROLES, plane="xy")


@pytest.mark.parametrize(
    "normal, norm", [((0.0, 0.0, 0.0), "0"), ((0.0, 2.0, 0.0), "2"), ((0.0, 1.0 + 1e-5, 0.0), "1.00001")]
)
def test_zero_or_non_unit_normal(model, contacts, normal, norm):
    with pytest.raises(ContactError, match=rf"contact 'bad': face normal \[.*\] has norm {norm}, not 1"):
        JamAnalyzer(model, with_first(contacts, palm_contact(face_normal=normal)), ROLES, plane="xy")


def test_non_unit_normal_of_a_fixed_contact(model, contacts):
    bad = Contact("bad", "universe", "block", (0.3, 0.0, 0.0), (0.0, 0.5, 0.0), "sliding", 0.5)
    with pytest.raises(ContactError, match=r"contact 'bad': normal \[0.0, 0.5, 0.0\] has norm 0.5, not 1"):
        JamAnalyzer(model, with_first(contacts, bad), ROLES, plane="xy")


def test_unknown_mode_lists_the_modes(model, contacts):
    with pytest.raises(ContactError, match=r"contact 'bad': mode 'slipping' is not one of \['rolling', 'sliding'\]"):
        JamAnalyzer(model, with_first(contacts, palm_contact(mode="slipping")), ROLES, plane="xy")


def test_contact_between_a_body_and_itself(model, contacts):
    bad = Contact("bad", "block", "block_planar", (0.3, 0.0, 0.0), (0.0, 1.0, 0.0), "sliding", 0.5)
    with pytest.raises(ContactError, match=r"contact 'bad': bodies A and B \('block' and 'block_planar'\) move with the same joint"):
        JamAnalyzer(model, with_first(contacts, bad), ROLES, plane="xy")


def test_contact_between_the_world_and_itself(model, contacts):
    bad = Contact("bad", "universe", "world", (0.3, 0.0, 0.0), (0.0, 1.0, 0.0), "sliding", 0.5)
    with pytest.raises(ContactError, match=r"\('universe' and 'world'\) are both the fixed world"):
        JamAnalyzer(model, with_first(contacts, bad), ROLES, plane="xy")


def test_no_contacts(model):
    with pytest.raises(InputError, match=r"contacts: at least one contact is needed"):
        JamAnalyzer(model, [], ROLES, plane="xy")


def test_something_that_is_not_a_contact(model, contacts):
    with pytest.raises(InputError, match=r"contacts: 'left' is not a contact source \(it has no bind\(model\) method\)"):
        JamAnalyzer(model, ["left"] + list(contacts[1:]), ROLES, plane="xy")


# --- contacts apart or penetrating ---------------------------------------------------------------


@pytest.mark.parametrize(
    "y, message",
    [(0.1, r"vertex is 0.1 m away from the face \(the bodies are apart\)"), (-0.1, r"vertex penetrates the face by 0.1 m")],
)
def test_contact_apart_or_penetrating_gives_the_distance(analyzer, point, y, message):
    q = point.q.copy()
    q[1] = y  # lift or sink the block
    with pytest.raises(ContactError, match=rf"contact 'left_palm': {message} at this q; tolerance 1e-06 m") as error:
        analyzer.analyze(q, point.v_plan)
    assert error.value.contact == "left_palm"


def test_contact_within_its_touch_tolerance_is_accepted(analyzer, point):
    q = point.q.copy()
    q[1] = 1e-7
    assert analyzer.analyze(q, point.v_plan).jamming_matrix is not None


@pytest.mark.parametrize("tolerance", [-1.0, np.nan, "tight"])
def test_bad_touch_tolerance(model, contacts, tolerance):
    bad = palm_contact(face_point=(0.0, 0.0, 0.0), touch_tolerance=tolerance)
    with pytest.raises(ContactError, match=r"contact 'bad': touch_tolerance = .* (must be finite and >= 0|is not a number)"):
        JamAnalyzer(model, with_first(contacts, bad), ROLES, plane="xy")


# --- role counts, planes, plans ------------------------------------------------------------------


def test_role_counts_say_how_many_coordinates_are_needed(model, contacts):
    with pytest.raises(RoleError, match=r"the contacts impose 2 .* but 3 coordinates are passive or effort-controlled \(block_planar\); make 1 coordinate\(s\) fewer passive or effort-controlled"):
        JamAnalyzer(model, contacts[:2], ROLES, plane="xy")


def test_role_counts_with_rolling_contacts_hint_at_the_plane(model, contacts):
    rolling = [Contact(f"r{i}", "universe", "block", (0.3 + i, 0.0, 0.0), (0.0, 1.0, 0.0), "rolling", 0.5) for i in range(2)]
    with pytest.raises(RoleError, match=r"impose 6 .* but 3 coordinates .* \(if the system is planar, pass plane= for 2 rows per rolling contact\); make 3 coordinate\(s\) more"):
        JamAnalyzer(model, rolling, ROLES)


def test_3d_analysis_of_a_planar_system(model):
    rolling = [Contact("r", "universe", "block", (0.3, 0.0, 0.0), (0.0, 1.0, 0.0), "rolling", 0.5)]
    analyzer = JamAnalyzer(model, rolling, ROLES)
    point = block_in_palm().plan(0.3)
    with pytest.raises(PlanarSystemError, match=r"only in a plane with world normal \[0.0, 0.0, 1.0\].*pass plane="):
        analyzer.analyze(point.q, point.v_plan)


def test_planar_analysis_of_a_contact_that_leaves_the_plane(model, contacts):
    tilted = palm_contact(face_normal=(0.0, np.sqrt(0.5), np.sqrt(0.5)))
    analyzer = JamAnalyzer(model, with_first(contacts, tilted), ROLES, plane="xy")
    with pytest.raises(PlanarSystemError, match=r"contact 'bad' is not planar.*analyse in 3D"):
        analyzer.analyze(block_in_palm().plan(0.3).q, {"finger_joint": -1.0})


@pytest.mark.parametrize("plane, message", [("xz", r"plane: 'xz' is not one of \['xy', 'yz', 'zx'\]"), ((0.0, 0.0, 2.0), r"plane: normal \[0.0, 0.0, 2.0\] is not unit length"), ((0.0, 1.0), r"plane: expected a unit vector of shape \(3,\)")])
def test_bad_plane(model, contacts, plane, message):
    with pytest.raises(InputError, match=message):
        JamAnalyzer(model, contacts, ROLES, plane=plane)


def test_no_position_joint_moving(analyzer, point):
    with pytest.raises(InputError, match=r"v_plan: no position-controlled joint moves: nothing can jam"):
        analyzer.analyze(point.q, {"finger_joint": 0.0})


def test_jammed_joint_that_does_not_move():
    """Named jammed joints none of which has planned motion: nothing named can jam."""
    model = pusher_model()
    analyzer = JamAnalyzer(model, pusher_contacts(finger_normal=(1.0, 0.0, 0.0)), {"pusher": "position", "lift": "position"}, plane="xy")
    q = pin.neutral(model)
    with pytest.raises(InputError, match=r"jammed: none of the jammed joints \['lift'\] moves"):
        analyzer.analyze(q, {"pusher": 1.0, "lift": 0.0}, jammed=["lift"])


def test_jammed_names_no_joint(analyzer, point):
    with pytest.raises(InputError, match=r"jammed: names no joint"):
        analyzer.analyze(point.q, point.v_plan, jammed=[])


def pusher_model() -> pin.Model:
    """A 2 × 1 block on a planar joint, pushed along x by a prismatic pusher (and a lift joint)."""
    model = pin.Model()
    block = model.addJoint(0, pin.JointModelPlanar(), pin.SE3.Identity(), "block_planar")
    model.appendBodyToJoint(block, pin.Inertia.FromBox(1.0, 2.0, 1.0, 0.2), pin.SE3(np.eye(3), np.array([1.0, 0.5, 0.0])))
    model.addBodyFrame("block", block, pin.SE3.Identity(), model.addJointFrame(block))
    pusher = model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "pusher")
    model.appendBodyToJoint(pusher, pin.Inertia.FromBox(0.1, 0.1, 0.1, 0.1), pin.SE3.Identity())
    model.addBodyFrame("pusher_link", pusher, pin.SE3.Identity(), model.addJointFrame(pusher))
    lift = model.addJoint(0, pin.JointModelPY(), pin.SE3.Identity(), "lift")
    model.appendBodyToJoint(lift, pin.Inertia.FromBox(0.1, 0.1, 0.1, 0.1), pin.SE3.Identity())
    model.gravity = pin.Motion(np.array([0.0, -9.81, 0.0]), np.zeros(3))
    return model


def pusher_contacts(finger_normal):
    palm = dict(face_body="universe", face_normal=(0.0, 1.0, 0.0), mode="sliding", mu=0.3)
    return [
        VertexFaceContact("left_palm", "block", (0.0, 0.0, 0.0), **palm),
        VertexFaceContact("right_palm", "block", (2.0, 0.0, 0.0), **palm),
        VertexFaceContact("push", "block", (0.0, 0.5, 0.0), face_body="pusher_link", face_normal=finger_normal, mode="sliding", mu=0.3),
    ]


def test_sliding_contact_that_does_not_slip():
    # The pusher moves along x and pushes the block's left face along its normal x: the
    # block goes with it, so the "sliding" pusher contact has no tangential speed.
    model = pusher_model()
    analyzer = JamAnalyzer(model, pusher_contacts(finger_normal=(1.0, 0.0, 0.0)), {"pusher": "position", "lift": "position"}, plane="xy")
    with pytest.raises(NoSlipError, match=r"contact 'push': declared sliding but the plan gives it a tangential speed of .* it does not slip; declare it rolling or change the plan") as error:
        analyzer.analyze(pin.neutral(model), {"pusher": 1.0, "lift": 0.0})
    assert error.value.contact == "push" and error.value.tangential_speed < 1e-9


# --- tolerances ----------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["singular_condition", "slip", "cone", "zero_row", "witness_margin", "certificate_residual"])
@pytest.mark.parametrize("value", [0.0, -1.0, np.nan, np.inf])
def test_tolerances_must_be_finite_and_positive(name, value):
    with pytest.raises(InputError, match=rf"Tolerances.{name}: must be a finite positive number, got"):
        Tolerances(**{name: value})


def test_tolerances_residual_below_witness_margin():
    with pytest.raises(InputError, match=r"Tolerances.certificate_residual: must be at most witness_margin / 1000"):
        Tolerances(certificate_residual=1e-10, witness_margin=1e-8)


def test_tolerances_require_exact_is_a_bool():
    with pytest.raises(InputError, match=r"Tolerances.require_exact: must be True or False, got 'yes'"):
        Tolerances(require_exact="yes")


# --- values that are not what they claim to be: complex, booleans, strings, non-sequences ----------
# v_plan="fast" used to raise ValueError, 1j TypeError, contacts=None TypeError, a NaN joint
# placement LinAlgError; a complex q was silently truncated and mu=True accepted as 1.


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
