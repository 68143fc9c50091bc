"""URDFs are checked before Pinocchio reads them (jampin.robots.urdf_check)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from jampin.exceptions import InputError, UrdfError
from jampin.robots.example_robots import example_robot_data_share, robot_files
from jampin.robots.models import load_urdf
from jampin.robots.urdf_check import UrdfLimits, check_urdf

INERTIAL = (
    '<inertial><mass value="{mass}"/>'
    '<inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial>'
)


def link(name: str, mass: str = "1", extra: str = "") -> str:
    return f'<link name="{name}">{INERTIAL.format(mass=mass)}{extra}</link>'


def joint(name: str, parent: str, child: str, kind: str = "revolute", axis: str = "0 0 1") -> str:
    limit = '<limit lower="-1" upper="1" effort="1" velocity="1"/>' if kind != "fixed" else ""
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="0 0 0.1"/><axis xyz="{axis}"/>{limit}</joint>'
    )


def write(folder: Path, body: str, name: str = "robot.urdf") -> Path:
    path = folder / name
    path.write_text(f'<robot name="test">{body}</robot>')
    return path


def chain(count: int, kind: str = "revolute") -> str:
    parts = [link("l0")]
    for i in range(1, count + 1):
        parts += [link(f"l{i}"), joint(f"j{i}", f"l{i - 1}", f"l{i}", kind)]
    return "".join(parts)


def star(count: int) -> str:
    parts = [link("base")]
    for i in range(count):
        parts += [link(f"l{i}"), joint(f"j{i}", "base", f"l{i}")]
    return "".join(parts)


def write_stl(path: Path, triangles: np.ndarray) -> None:
    """A binary STL of triangles, shape (t, 3, 3) [m]."""
    records = np.zeros(len(triangles), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    records["v"] = triangles
    path.write_bytes(b"\0" * 80 + np.uint32(len(triangles)).tobytes() + records.tobytes())


def tetrahedron(size: float) -> np.ndarray:
    v = size * np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    return v[[[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]]


def test_a_deep_chain_is_refused_before_pinocchio_parses_it(tmp_path):
    # A chain of 5,000 links crashed Pinocchio's parser (stack overflow). Run in a child
    # process so that a crash shows up as a failed test rather than a dead test session.
    path = write(tmp_path, chain(5000, "fixed"))
    code = (
        "import sys\nfrom jampin.robots.models import load_urdf\nfrom jampin.exceptions import UrdfError\n"
        f"try:\n    load_urdf({str(path)!r})\nexcept UrdfError as e:\n    print(e)\n    sys.exit(3)\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 3, run.stderr
    assert str(path) in run.stdout
    assert "5001 links, more than the limit 1000" in run.stdout
    with pytest.raises(UrdfError, match="link 'l201' is 201 joints from the root, more than the depth limit 200"):
        check_urdf(path, limits=UrdfLimits(links=10_000))
    shallow = write(tmp_path, chain(300, "fixed"), "shallow.urdf")
    with pytest.raises(UrdfError, match="link 'l201' is 201 joints from the root"):
        load_urdf(shallow)


def test_many_degrees_of_freedom_are_refused_before_create_data(tmp_path):
    # 1,000 revolute joints took 23 GiB in createData; a star keeps the tree shallow.
    path = write(tmp_path, star(999))
    with pytest.raises(UrdfError, match=r"999 degrees of freedom, more than the limit 200 \(.*cube"):
        load_urdf(path)
    with pytest.raises(UrdfError, match="1001 links, more than the limit 1000"):
        check_urdf(write(tmp_path, star(1000) + "", "again.urdf"), limits=UrdfLimits(dofs=2000))
    assert isinstance(UrdfError(path, "x"), InputError)


def test_the_limits_take_every_example_robot_data_robot_that_pinocchio_reads():
    share = example_robot_data_share()
    largest = {"dofs": 0, "depth": 0, "links": 0}
    checked = 0
    for name, (urdf, _) in robot_files().items():
        if name == "ur3":  # not a URDF Pinocchio reads ("No name given for the robot")
            with pytest.raises(UrdfError, match="no <link>"):
                check_urdf(urdf, [share])
            continue
        result = check_urdf(urdf, [share])
        checked += 1
        for key in largest:
            largest[key] = max(largest[key], getattr(result, key))
    assert checked > 60
    limits = UrdfLimits()
    assert largest["dofs"] * 1.5 < limits.dofs and largest["depth"] * 5 < limits.depth
    assert largest["links"] * 5 < limits.links


def test_a_huge_mesh_is_refused_without_being_read(tmp_path):
    mesh = tmp_path / "huge.stl"
    with open(mesh, "wb") as file:
        file.truncate(100_000_000)  # sparse: 100 MB on paper, nothing on disk
    body = link("base", extra='<collision><geometry><mesh filename="huge.stl"/></geometry></collision>')
    path = write(tmp_path, body)
    with pytest.raises(UrdfError, match=r"link 'base': collision mesh 'huge.stl' has 100000000 bytes, more than the limit 10000000"):
        load_urdf(path)


def test_relative_mesh_paths_are_taken_from_the_urdf_folder(tmp_path, monkeypatch):
    (tmp_path / "robot" / "meshes").mkdir(parents=True)
    write_stl(tmp_path / "robot" / "meshes" / "part.stl", tetrahedron(0.1))
    body = link("base", extra='<collision><geometry><mesh filename="meshes/part.stl"/></geometry></collision>')
    path = write(tmp_path / "robot", body)
    monkeypatch.chdir(tmp_path)  # elsewhere than the URDF's folder
    robot = load_urdf(Path("robot") / "robot.urdf")
    mesh = robot.geometry.geometryObjects[0]
    assert Path(mesh.meshPath) == (tmp_path / "robot" / "meshes" / "part.stl").resolve()
    assert mesh.geometry.num_vertices > 0
    missing = write(tmp_path, body.replace("part.stl", "gone.stl"), "missing.urdf")
    with pytest.raises(UrdfError, match=r"collision mesh 'meshes/gone.stl' not found .*URDF's folder"):
        load_urdf(missing)


def test_package_paths_use_package_dirs(tmp_path):
    (tmp_path / "pkg" / "meshes").mkdir(parents=True)
    write_stl(tmp_path / "pkg" / "meshes" / "part.stl", tetrahedron(0.1))
    body = link("base", extra='<collision><geometry><mesh filename="package://pkg/meshes/part.stl"/></geometry></collision>')
    path = write(tmp_path, body)
    checked = check_urdf(path, [tmp_path])
    assert checked.meshes == ((tmp_path / "pkg" / "meshes" / "part.stl").resolve(),)
    assert str(checked.meshes[0]) in checked.xml
    with pytest.raises(UrdfError, match="package_dirs: none given"):
        check_urdf(path)


def test_a_nan_mass_is_refused_naming_the_link(tmp_path):
    path = write(tmp_path, link("base") + link("arm", mass="nan") + joint("shoulder", "base", "arm"))
    with pytest.raises(UrdfError, match=r"<mass value='nan'> of link 'arm' is not a finite number"):
        load_urdf(path)
    negative = write(tmp_path, link("base", mass="-2"), "negative.urdf")
    with pytest.raises(UrdfError, match=r"<mass value='-2'> of link 'base' is negative"):
        load_urdf(negative)


def test_a_zero_joint_axis_is_refused_naming_the_joint(tmp_path):
    path = write(tmp_path, link("base") + link("arm") + joint("shoulder", "base", "arm", axis="0 0 0"))
    with pytest.raises(UrdfError, match=r"joint 'shoulder' \(revolute\) has the zero axis '0 0 0'"):
        load_urdf(path)
    placement = write(tmp_path, link("base") + link("arm") + joint("elbow", "base", "arm").replace('xyz="0 0 0.1"', 'xyz="0 nan 0.1"'), "nan.urdf")
    with pytest.raises(UrdfError, match=r"<origin xyz='0 nan 0.1'> of joint 'elbow' is not a finite number"):
        load_urdf(placement)


def test_broken_trees_and_xml_are_named(tmp_path):
    cases = {
        "cycle": (link("a") + link("b") + joint("ab", "a", "b") + joint("ba", "b", "a"), "roots are \\[\\]|cycle"),
        "orphan": (link("a") + link("b"), r"roots are \['a', 'b'\]"),
        "unknown": (link("a") + joint("ab", "a", "nowhere"), "child link 'nowhere' is not a <link>"),
        "type": (link("a") + link("b") + joint("ab", "a", "b", kind="ball"), "type 'ball'"),
        "twice": (link("a") + link("a"), r"repeated or missing: \['a'\]"),
    }
    for name, (body, message) in cases.items():
        with pytest.raises(UrdfError, match=message):
            check_urdf(write(tmp_path, body, f"{name}.urdf"))
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot><link name='a'></robot>")
    with pytest.raises(UrdfError, match="not well-formed XML: mismatched tag: line 1"):
        check_urdf(bad)
    nested = tmp_path / "nested.urdf"
    nested.write_text("<robot>" + "<a>" * 100_000 + "</a>" * 100_000 + "</robot>")
    with pytest.raises(UrdfError, match="nested 65 deep .* more than the limit 64"):
        check_urdf(nested)


def test_entity_declarations_are_refused(tmp_path):
    bomb = tmp_path / "bomb.urdf"
    entities = "".join(f'<!ENTITY e{i} "&e{i - 1};&e{i - 1};&e{i - 1};&e{i - 1};">' for i in range(1, 30))
    bomb.write_text(f'<?xml version="1.0"?><!DOCTYPE robot [<!ENTITY e0 "lol">{entities}]><robot name="&e29;"/>')
    with pytest.raises(UrdfError, match="document type declaration"):
        check_urdf(bomb)


def test_a_large_file_is_refused_before_it_is_read(tmp_path):
    path = tmp_path / "big.urdf"
    with open(path, "wb") as file:
        file.truncate(20_000_000)
    with pytest.raises(UrdfError, match="20000000 bytes, more than the limit 10000000"):
        check_urdf(path)
    assert os.path.getsize(path) == 20_000_000


def test_a_scene_file_with_a_nan_mass_exits_2_naming_the_link(tmp_path, capsys):
    from jampin.cli.main import main
    from jampin.robots.bundled_urdf import urdf_path

    scene = (Path(__file__).parent.parent / "jampin" / "scenes" / "files" / "block_in_palm.toml").read_text()
    assert 'bundled_urdf = "block_in_palm.urdf"' in scene
    (tmp_path / "scene.toml").write_text(scene.replace('bundled_urdf = "block_in_palm.urdf"', 'urdf = "bad.urdf"'))
    urdf = urdf_path("block_in_palm.urdf").read_text()
    assert urdf.count('<mass value="1"/>') == 1
    (tmp_path / "bad.urdf").write_text(urdf.replace('<mass value="1"/>', '<mass value="nan"/>'))
    assert main(["analyze", str(tmp_path / "scene.toml")]) == 2
    error = capsys.readouterr().err
    assert "bad.urdf" in error and "<mass value='nan'> of link 'block' is not a finite number" in error
