"""A URDF checked before Pinocchio reads it: bounded in size, sound in its numbers, meshes found.

Pinocchio trusts its URDF. Its parser recurses along the kinematic tree (a chain
of about 5,000 links overflows the stack and kills the process), ``createData``
allocates memory growing with the cube of the degrees of freedom (about
64 B·nv³ measured: 0.07 GB at 100, 0.5 GB at 200, 1 GB at 250; 8 GB at 500), its mesh
loader takes about 0.5 s and 30 MB per MB of STL, a NaN mass loads as a massless
link and a zero joint axis as a joint that does not move. :func:`check_urdf`
reads the file once and refuses all of these, before any of that work, with a
:class:`jampin.exceptions.UrdfError` naming the file, the element and the number.

The XML is read by the standard library's expat parser with every document type
declaration refused (no entity expansion, no external resources), and a bounded
nesting depth. yourdfpy is not used for the check: it parses with lxml and logs
rather than raises on malformed elements, and the text Pinocchio reads must be
the file's own (with mesh paths made absolute), not a re-serialization.

Mesh paths are resolved the way URDF tools do: ``package://pkg/rest`` (and
``model://``) in the folders of ``package_dirs`` (each the parent of package
folders; ``ROS_PACKAGE_PATH`` when none are given, as Pinocchio does),
``file://`` and absolute paths as they are, and plain relative paths against the
URDF's own folder. The checked text carries absolute mesh paths, so Pinocchio
loads exactly the files that were checked.

The limits (:class:`UrdfLimits`) are about ten times what the robots of
example-robot-data 6 need (docs/reliability.md lists the measurements).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from xml.etree import ElementTree
from xml.parsers import expat

from jampin.exceptions import UrdfError

#: A joint axis shorter than this has no direction.
ZERO_AXIS = 1e-9

#: Degrees of freedom of each URDF joint type (Pinocchio's nv).
JOINT_DOFS = {"fixed": 0, "revolute": 1, "continuous": 1, "prismatic": 1, "planar": 3, "floating": 6}
MOVING_AXIS = ("revolute", "continuous", "prismatic", "planar")
#: Numeric attributes of URDF elements that must be finite: element tag -> attributes.
NUMBERS = {
    "origin": ("xyz", "rpy"),
    "axis": ("xyz",),
    "mass": ("value",),
    "inertia": ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"),
    "limit": ("lower", "upper", "effort", "velocity"),
    "box": ("size",),
    "cylinder": ("radius", "length"),
    "sphere": ("radius",),
    "capsule": ("radius", "length"),
    "mesh": ("scale",),
}
NONNEGATIVE = {"mass": "value", "cylinder": "radius", "sphere": "radius", "capsule": "radius"}


@dataclass(frozen=True)
class UrdfLimits:
    """What :func:`check_urdf` accepts.

    Attributes:
        file_bytes: size of the URDF file [bytes] (largest in example-robot-data: 0.2 MB).
        links: number of links (largest: 130, tiago_dual).
        depth: joints on the longest path from the root link (largest: 21, tiago);
            Pinocchio's parser recurses this deep.
        dofs: degrees of freedom of the URDF's joints (largest: 101, tiago_dual);
            ``createData`` needs about 64 B·nv³ (0.5 GB at 200).
        mesh_bytes: size of one collision mesh file [bytes] (largest: 3.4 MB);
            Pinocchio loads about 2 MB of STL per second.
        xml_depth: nesting of XML elements (a URDF needs 5 or 6).
    """

    file_bytes: int = 10_000_000
    links: int = 1_000
    depth: int = 200
    dofs: int = 200
    mesh_bytes: int = 10_000_000
    xml_depth: int = 64


@dataclass(frozen=True)
class CheckedUrdf:
    """A URDF that passed :func:`check_urdf`.

    Attributes:
        path: the file.
        xml: its text with every mesh path resolved to an absolute path.
        root: the parsed element tree (of ``xml``).
        links: number of links.
        dofs: degrees of freedom of its joints.
        depth: joints on the longest path from the root link.
        meshes: the collision mesh files, absolute.
    """

    path: Path
    xml: str
    root: ElementTree.Element
    links: int
    dofs: int
    depth: int
    meshes: tuple[Path, ...]

    def collision_names(self) -> dict[str, str]:
        """Pinocchio's name ``"<link>_<k>"`` of each ``<collision name=...>`` -> that name."""
        return {
            f"{link.get('name')}_{k}": collision.get("name")
            for link in self.root.findall("link")
            for k, collision in enumerate(link.findall("collision"))
            if collision.get("name")
        }


def check_urdf(
    path: str | Path, package_dirs: Sequence[str | Path] = (), limits: UrdfLimits = UrdfLimits()
) -> CheckedUrdf:
    """Read and check a URDF; return its text with absolute mesh paths.

    Args:
        path: the URDF file.
        package_dirs: folders holding the packages of ``package://`` mesh paths.
        limits: the sizes accepted.

    Raises:
        FileNotFoundError: the URDF does not exist.
        UrdfError: the file is too large, not well-formed XML, has a DTD, is too
            deep or too large a tree, has a non-finite or negative number, a zero
            joint axis, a broken tree, or a collision mesh missing or too large.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"URDF {str(path)!r} does not exist")
    size = path.stat().st_size
    if size > limits.file_bytes:
        raise UrdfError(path, f"the file has {size} bytes, more than the limit {limits.file_bytes}")
    root = parse_xml(path, path.read_bytes(), limits.xml_depth)
    if root.tag != "robot":
        raise UrdfError(path, f"the root element is <{root.tag}>, not <robot>")
    check_numbers(path, root)
    links = [link.get("name") for link in root.findall("link")]
    if not links:
        raise UrdfError(path, "it has no <link>")
    if len(links) > limits.links:
        raise UrdfError(path, f"{len(links)} links, more than the limit {limits.links}")
    if len(set(links)) != len(links) or None in links:
        repeated = sorted({str(n) for n in links if links.count(n) > 1})
        raise UrdfError(path, f"every <link> needs a unique name; repeated or missing: {repeated}")
    dofs, depth = check_tree(path, root, set(links), limits)
    meshes = resolve_meshes(path, root, package_dirs, limits)
    xml = ElementTree.tostring(root, encoding="unicode")
    return CheckedUrdf(path, xml, root, len(links), dofs, depth, meshes)


def parse_xml(path: Path, text: bytes, max_depth: int) -> ElementTree.Element:
    """The element tree of ``text``, read by expat with DTDs refused and the nesting bounded."""
    builder = ElementTree.TreeBuilder()
    parser = expat.ParserCreate()
    depth = 0

    def start(tag: str, attributes: dict[str, str]) -> None:
        nonlocal depth
        depth += 1
        if depth > max_depth:
            raise UrdfError(
                path, f"XML elements nested {depth} deep at <{tag}> (line {parser.CurrentLineNumber}), "
                f"more than the limit {max_depth}"
            )
        builder.start(tag, attributes)

    def end(tag: str) -> None:
        nonlocal depth
        depth -= 1
        builder.end(tag)

    def doctype(name: str, *_: object) -> None:
        raise UrdfError(
            path, f"a document type declaration (<!DOCTYPE {name}>) is not accepted in a URDF "
            "(entities could expand without bound)"
        )

    parser.StartElementHandler, parser.EndElementHandler = start, end
    parser.CharacterDataHandler = builder.data
    parser.StartDoctypeDeclHandler = doctype
    parser.EntityDeclHandler = doctype
    try:
        parser.Parse(text, True)
    except expat.ExpatError as error:
        raise UrdfError(path, f"not well-formed XML: {error}") from None
    return builder.close()


def check_numbers(path: Path, root: ElementTree.Element) -> None:
    """Refuse a numeric attribute that is not finite, or negative where it must not be."""
    for tag, attributes in NUMBERS.items():
        for element in root.iter(tag):
            for attribute in attributes:
                text = element.get(attribute)
                if text is None:
                    continue
                values = numbers(text)
                if values is None or not all(math.isfinite(v) for v in values):
                    raise UrdfError(
                        path, f"<{tag} {attribute}={text!r}> of {element_owner(root, element)} "
                        "is not a finite number"
                        + ("" if tag != "mass" else " (a NaN mass would load the link massless)")
                    )
                if NONNEGATIVE.get(tag) == attribute and values[0] < 0.0:
                    owner = element_owner(root, element)
                    raise UrdfError(path, f"<{tag} {attribute}={text!r}> of {owner} is negative")


def numbers(text: str) -> list[float] | None:
    """The whitespace-separated numbers of an attribute, or None if one is not a number."""
    try:
        return [float(word) for word in text.split()]
    except ValueError:
        return None


def element_owner(root: ElementTree.Element, element: ElementTree.Element) -> str:
    """``link 'name'`` or ``joint 'name'`` holding ``element`` (for messages)."""
    for kind in ("link", "joint"):
        for owner in root.findall(kind):
            if any(child is element for child in owner.iter()):
                return f"{kind} {owner.get('name')!r}"
    return "the robot"


def check_tree(
    path: Path, root: ElementTree.Element, links: set[str], limits: UrdfLimits
) -> tuple[int, int]:
    """Check the joints form a tree within the limits; return (dofs, depth)."""
    parent_of: dict[str, str] = {}
    dofs = 0
    for joint in root.findall("joint"):
        name, kind = joint.get("name"), joint.get("type")
        if kind not in JOINT_DOFS:
            raise UrdfError(path, f"joint {name!r} has type {kind!r}, not one of {sorted(JOINT_DOFS)}")
        parent, child = joint.find("parent"), joint.find("child")
        ends = [None if e is None else e.get("link") for e in (parent, child)]
        for role, link in zip(("parent", "child"), ends):
            if link not in links:
                raise UrdfError(path, f"joint {name!r}: {role} link {link!r} is not a <link> of the file")
        if ends[1] in parent_of:
            raise UrdfError(path, f"link {ends[1]!r} is the child of two joints")
        parent_of[ends[1]] = ends[0]
        dofs += JOINT_DOFS[kind]
        if kind in MOVING_AXIS:
            check_axis(path, joint)
    if dofs > limits.dofs:
        raise UrdfError(
            path, f"{dofs} degrees of freedom, more than the limit {limits.dofs} "
            "(the memory of Pinocchio's data grows as their cube: 0.5 GB at 200, 8 GB at 500)"
        )
    depth = tree_depth(path, parent_of, limits.depth)
    roots = sorted(links - set(parent_of))
    if len(roots) != 1:
        raise UrdfError(path, f"the links must form one tree; its roots are {roots}")
    return dofs, depth


def check_axis(path: Path, joint: ElementTree.Element) -> None:
    """Refuse a zero axis (the joint would not move)."""
    axis = joint.find("axis")
    values = [1.0, 0.0, 0.0] if axis is None or axis.get("xyz") is None else numbers(axis.get("xyz"))
    if values is None or len(values) != 3:
        raise UrdfError(path, f"joint {joint.get('name')!r}: <axis xyz> needs 3 numbers")
    if math.sqrt(sum(v * v for v in values)) < ZERO_AXIS:
        raise UrdfError(
            path, f"joint {joint.get('name')!r} ({joint.get('type')}) has the zero axis "
            f"{axis.get('xyz')!r}: it would not move"
        )


def tree_depth(path: Path, parent_of: dict[str, str], limit: int) -> int:
    """Joints on the longest root-to-link path, walking iteratively (memoized); refuse cycles."""
    depth: dict[str, int] = {}
    for link in parent_of:
        chain = []
        current = link
        while current in parent_of and current not in depth:
            if len(chain) > len(parent_of):
                raise UrdfError(path, f"the joints form a cycle through link {link!r}")
            chain.append(current)
            current = parent_of[current]
        base = depth.get(current, 0)
        for offset, node in enumerate(reversed(chain), start=1):
            depth[node] = base + offset
        if depth.get(link, 0) > limit:
            raise UrdfError(
                path, f"link {link!r} is {depth[link]} joints from the root, more than the "
                f"depth limit {limit}"
            )
    return max(depth.values(), default=0)


def resolve_meshes(
    path: Path, root: ElementTree.Element, package_dirs: Sequence[str | Path], limits: UrdfLimits
) -> tuple[Path, ...]:
    """Make every mesh path absolute in ``root``; check the collision meshes exist and fit."""
    dirs = [Path(d) for d in package_dirs]
    if not dirs and os.environ.get("ROS_PACKAGE_PATH"):
        dirs = [Path(d) for d in os.environ["ROS_PACKAGE_PATH"].split(os.pathsep) if d]
    found = []
    for link in root.findall("link"):
        for kind in ("collision", "visual"):
            for element in link.findall(kind):
                for mesh in element.iter("mesh"):
                    filename = mesh.get("filename") or ""
                    resolved = mesh_file(filename, path.parent, dirs)
                    if resolved is not None:
                        mesh.set("filename", str(resolved))
                    if kind == "visual":
                        continue
                    where = f"link {link.get('name')!r}: collision mesh {filename!r}"
                    if resolved is None:
                        searched = ", ".join(str(d) for d in dirs) or "none given"
                        raise UrdfError(
                            path, f"{where} not found (relative paths are taken from the URDF's "
                            f"folder, package:// ones from package_dirs: {searched})"
                        )
                    size = resolved.stat().st_size
                    if size > limits.mesh_bytes:
                        raise UrdfError(
                            path, f"{where} has {size} bytes, more than the limit {limits.mesh_bytes}; "
                            "simplify it (or model the part with primitives)"
                        )
                    found.append(resolved)
    return tuple(found)


def mesh_file(filename: str, folder: Path, package_dirs: Sequence[Path]) -> Path | None:
    """The absolute file of a URDF mesh path, or None if it does not exist."""
    scheme, separator, rest = filename.partition("://")
    if separator and scheme in ("package", "model"):
        candidates = [d / rest.lstrip("/") for d in package_dirs]
    elif separator and scheme == "file":
        candidates = [Path(rest) if Path(rest).is_absolute() else folder / rest]
    elif separator:
        return None
    else:
        candidates = [Path(filename) if Path(filename).is_absolute() else folder / filename]
    for candidate in candidates:
        if candidate.is_file():
            return candidate.resolve()
    return None
