"""Write ``jampin/scenes/files/panda_push.toml`` from the Python builder ``jampin.scenes.panda_push``.

The builder finds its configurations by inverse kinematics, which a scene file
cannot do; the file lists them (``[sweep] configurations``), each with its
planned joint velocities. ``tests/test_scene_file.py`` checks that the file and
the builder agree. Run: ``python tools/make_panda_push_scene_file.py``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from jampin.scenes import panda_push
from jampin.scenes.panda_push import Grasp

S_VALUES = np.linspace(-0.1, 0.1, 5)  # [m] hand displacements of the configuration list
SPEED = 0.05  # [m/s] the builder's default

HEADER = """# The Panda drags a box grasped between its fingertips; one bottom corner of the box slides
# on the table. 3D, contacts found by coal on the Panda's fingertip boxes, the box and the table.
# Made by tools/make_panda_push_scene_file.py from jampin.scenes.panda_push (whose inverse
# kinematics gives the configurations): [plan] is the hand at s = 0, and [sweep] lists the
# configurations at s = {s} m, each with its planned joint velocities and the joints
# that really move (jammed; the others have rates at the level of the IK's rounding).

[scene]
name = "panda_push"
description = "the Panda drags a grasped box; a corner slides"
format = 1

[parameters]
mu_table = 0.3      # box-table friction
mu_fingers = 1.0    # box-fingertip friction (rubber)
grip = 10.0         # [N] squeeze of the force-controlled right finger
speed = 0.05        # [m/s] hand speed along world x

[robot]
example_robot_data = "panda"

[[workpieces]]
name = "box"                  # joint "box_joint" (free-flyer), frame and geometry "box"
shape = "box"
size = {size}
mass = {mass}

[[environment]]
name = "table"
shape = "halfspace"           # the solid z <= 0
normal = [0.0, 0.0, 1.0]
offset = 0.0

# Both fingertips roll (the grasp holds), the table corner slides: 3 + 3 + 1 = 7 constraint
# rows = 6 box coordinates + the force-controlled right finger.
[[contact_pairs]]
name = "left_tip"
a = "panda_leftfinger_3"
b = "box"
mu = "mu_fingers"
mode = "rolling"

[[contact_pairs]]
name = "right_tip"
a = "panda_rightfinger_3"
b = "box"
mu = "mu_fingers"
mode = "rolling"

[[contact_pairs]]
name = "table"
a = "table"
b = "box"
mu = "mu_table"
mode = "sliding"

[roles]
{roles}

[analysis]
touch_tolerance = 1e-7

"""


def velocities(v_plan: dict[str, float]) -> str:
    """Planned velocities as ``{ joint = "speed * r", ... }`` (linear in the hand speed)."""
    items = [
        f'{name} = "speed * {rate / SPEED!r}"' if rate else f"{name} = 0.0"
        for name, rate in v_plan.items()
    ]
    return "{ " + ", ".join(items) + " }"


def jammed(point) -> str:
    """The builder's jammed joints (the arm joints that really move) as a TOML array, or all moving."""
    names = point.jammed if point.jammed is not None else [n for n, v in point.v_plan.items() if v]
    return "[" + ", ".join(f'"{name}"' for name in names) + "]"


def main() -> None:
    scene, grasp = panda_push(speed=SPEED), Grasp()
    roles = {
        name: role.value
        for name, role in scene.analyzer.partition.joint_roles.items()
        if not name.startswith("box")
    }
    text = HEADER.format(
        s=", ".join(f"{s:g}" for s in S_VALUES),
        size=list(grasp.size),
        mass=grasp.mass,
        roles="\n".join(f'{name} = "{role}"' for name, role in roles.items()),
    )
    start = scene.plan(0.0)
    text += "[plan]\n"
    text += f"q = {[float(x) for x in start.q]!r}\n"
    text += f"v = {velocities(start.v_plan)}\n"
    text += 'tau = { panda_finger_joint2 = "-grip" }\n'
    text += f"jammed = {jammed(start)}\n\n[sweep]\nconfigurations = [\n"
    for s in S_VALUES:
        point = scene.plan(float(s))
        text += (
            f"  {{ q = {[float(x) for x in point.q]!r}, v = {velocities(point.v_plan)}, "
            f"jammed = {jammed(point)} }},\n"
        )
    text += "]\n"
    path = (
        Path(__file__).resolve().parent.parent / "jampin" / "scenes" / "files" / "panda_push.toml"
    )
    path.write_text(text)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
