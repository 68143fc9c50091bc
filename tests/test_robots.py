"""Loading URDFs and example-robot-data robots, composing scenes (jampin.robots.models)."""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin
import pytest

from jampin import InputError
from jampin.exceptions import UnknownNameError
from jampin.robots.bundled_urdf import urdf_path
from jampin.robots.models import (
    Obstacle,
    Primitive,
    Workpiece,
    available_robots,
    compose_scene,
    example_robot_data_share,
    load_robot,
    load_urdf,
)


@pytest.fixture(scope="module")
def panda():
    return load_robot("panda")


def test_share_folder_resolves_package_paths():
    assert (example_robot_data_share() / "example-robot-data" / "package.xml").is_file()


def test_robot_names_include_the_usual_ones():
    names = available_robots()
    for name in ("panda", "ur5", "allegro_right_hand", "panda_collision"):
        assert name in names
    assert "anymal" not in names  # two different anymals: only qualified names
    assert {"anymal_b_simple/anymal", "anymal_c_simple/anymal"} <= set(names)


def test_unknown_robot_lists_available_names():
    with pytest.raises(UnknownNameError, match=r"unknown example-robot-data robot 'pandaa'.*panda, panda_collision"):
        load_robot("pandaa")


def test_panda_has_collision_geometry_and_srdf_configuration(panda):
    assert panda.model.nq == 9 and panda.model.nv == 9
    names = [g.name for g in panda.geometry.geometryObjects]
    assert "panda_leftfinger_3" in names and "panda_hand_0" in names
    tip = panda.geometry.geometryObjects[panda.geometry.getGeometryId("panda_leftfinger_3")]
    np.testing.assert_allclose(2 * np.array(tip.geometry.halfSide), [17.5e-3, 15.2e-3, 18.5e-3])
    assert isinstance(panda.geometry.geometryObjects[0].geometry, coal.BVHModelBase)
    np.testing.assert_allclose(panda.neutral()[:4], [0.0, -0.785398, 0.0, -2.35619])


@pytest.mark.parametrize("name, nq", [("ur5", 6), ("allegro_right_hand", 16)])
def test_other_robots_load(name, nq):
    robot = load_robot(name)
    assert robot.model.nq == nq
    assert robot.geometry.ngeoms > 0


def test_urdf_collision_names_are_used_and_root_joints_work():
    robot = load_urdf(urdf_path("block_in_palm.urdf"))
    assert [g.name for g in robot.geometry.geometryObjects] == ["palm", "block_box", "finger_stick"]
    floating = load_urdf(urdf_path("block_in_palm.urdf"), root_joint="free-flyer")
    assert floating.model.nq == robot.model.nq + 7
    with pytest.raises(InputError, match="root_joint: 'fixed' is not one of"):
        load_urdf(urdf_path("block_in_palm.urdf"), root_joint="fixed")
    with pytest.raises(FileNotFoundError, match="nowhere.urdf"):
        load_urdf("nowhere.urdf")


def test_compose_scene_puts_everything_in_one_model_without_touching_inputs(panda):
    box = Primitive("box", (0.05, 0.04, 0.06), 0.2)
    placement = pin.SE3(np.eye(3), np.array([0.5, 0.0, 0.03]))
    table = Obstacle("table", coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0))
    disc = Workpiece("disc", Primitive("cylinder", (0.03, 0.01), 0.1), "planar")
    scene = compose_scene([panda], [Workpiece("box", box, placement=placement), disc], [table])
    assert panda.model.nq == 9 and panda.geometry.ngeoms == 17
    assert scene.model.nq == 9 + 7 + 4 and scene.model.nv == 9 + 6 + 3
    assert list(scene.model.names)[-2:] == ["box_joint", "disc_joint"]
    assert [g.name for g in scene.geometry.geometryObjects][-3:] == ["box", "disc", "table"]
    data = scene.model.createData()
    q = scene.reference_configurations["default"]
    np.testing.assert_allclose(q[:9], panda.neutral())
    pin.forwardKinematics(scene.model, data, q)
    assert data.oMi[scene.model.getJointId("box_joint")].isApprox(placement)
    inertia = scene.model.inertias[scene.model.getJointId("box_joint")]
    np.testing.assert_allclose(inertia.inertia, pin.Inertia.FromBox(0.2, 0.05, 0.04, 0.06).inertia)
    assert scene.geometry.geometryObjects[scene.geometry.getGeometryId("table")].parentJoint == 0


def test_urdf_workpiece_gets_its_own_joint_name(panda):
    scene = compose_scene([panda], [Workpiece("blk", urdf_path("block_in_palm.urdf"), "free-flyer")])
    assert "blk_joint" in list(scene.model.names)
    assert scene.model.existFrame("blk_joint")


def test_repeated_names_are_refused(panda):
    with pytest.raises(InputError, match=r"joint names \['panda_finger_joint1'"):
        compose_scene([panda, panda])
    box = Workpiece("box", Primitive("box", (0.1, 0.1, 0.1), 1.0))
    with pytest.raises(InputError, match="geometry name 'box' is already used"):
        compose_scene([], [box], [Obstacle("box", coal.Sphere(0.1))])


@pytest.mark.parametrize(
    "primitive, message",
    [
        (Primitive("cone", (0.1,), 1.0), "'cone' is not one of"),
        (Primitive("box", (0.1, 0.1), 1.0), "a box needs 3 positive dimensions"),
        (Primitive("sphere", (0.1,), 0.0), "must be > 0"),
    ],
)
def test_bad_primitives_are_refused(primitive, message):
    with pytest.raises(InputError, match=message):
        compose_scene([], [Workpiece("w", primitive)])


def test_robots_can_be_placed(panda):
    base = pin.SE3(pin.utils.rotate("z", 0.5), np.array([1.0, 2.0, 0.0]))
    scene = compose_scene([(panda, base)])
    data = scene.model.createData()
    pin.framesForwardKinematics(scene.model, data, panda.neutral())
    link0 = scene.model.getFrameId("panda_link0")
    assert data.oMf[link0].isApprox(base)


def test_locked_joints_in_python_fix_the_fingers_where_asked(panda):
    locked = load_robot("panda", locked_joints={"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.03})
    assert locked.model.nq == 7 and list(locked.model.names[1:]) == [f"panda_joint{k}" for k in range(1, 8)]
    np.testing.assert_allclose(locked.neutral(), panda.neutral()[:7])
    full_q = panda.neutral()
    full_q[7:] = [0.02, 0.03]
    placements = {}
    for robot, q in ((panda, full_q), (locked, locked.neutral())):
        data, geometry_data = robot.model.createData(), pin.GeometryData(robot.geometry)
        pin.forwardKinematics(robot.model, data, q)
        pin.updateGeometryPlacements(robot.model, data, robot.geometry, geometry_data)
        placements[robot.model.nq] = {
            g.name: geometry_data.oMg[i].homogeneous for i, g in enumerate(robot.geometry.geometryObjects)
        }
    for name in ("panda_leftfinger_3", "panda_rightfinger_3", "panda_hand_0"):
        np.testing.assert_allclose(placements[7][name], placements[9][name], atol=1e-12)
    assert panda.model.nq == 9  # the input is not modified


def test_locked_joints_of_a_composed_scene_and_bad_values(panda):
    table = Obstacle("table", coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0))
    box = Workpiece("box", Primitive("box", (0.05, 0.04, 0.06), 0.2))
    scene = compose_scene([panda], [box], [table], locked_joints={"panda_joint1": 0.3, "panda_finger_joint1": 0.01})
    assert scene.model.nq == 9 + 7 - 2 and "box_joint" in scene.model.names
    with pytest.raises(UnknownNameError, match=r"unknown joint 'panda_joint9' in locked_joints; valid names are: .*panda_joint1"):
        load_robot("panda", locked_joints={"panda_joint9": 0.0})
    with pytest.raises(InputError, match=r"locked_joints\['box_joint'\]: expected shape \(7,\)"):
        compose_scene([panda], [box], locked_joints={"box_joint": [0.0, 0.0, 0.1]})
    with pytest.raises(InputError, match=r"locked_joints\['panda_joint2'\]: contains NaN"):
        load_robot("panda", locked_joints={"panda_joint2": float("nan")})
    with pytest.raises(InputError, match="not normalized"):
        compose_scene([panda], [box], locked_joints={"box_joint": [0.0, 0.0, 0.1, 0.0, 0.0, 0.0, 2.0]})
