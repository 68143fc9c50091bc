"""Write ``jampin/scenes/files/panda_face_push.toml`` from ``jampin.scenes.panda_face_push``.

As for ``panda_push.toml``, the builder's inverse kinematics gives the
configurations, which the file lists. Run: ``python tools/make_panda_face_push_scene_file.py``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from make_panda_push_scene_file import SPEED, jammed, velocities

from jampin.scenes.panda_face_push import (
    BOX,
    FENCE_Y,
    fingertip_in_finger,
    fingertip_in_hand,
    panda_face_push,
)
from jampin.scenes.panda_push import panda_push_world

S_VALUES = np.linspace(-0.04, 0.02, 4)  # [m] hand displacements of the configuration list

HEADER = """# The Panda's left fingertip pushes a box lying flat on the table along a fence. 3D: the box's
# bottom face is one sliding face contact (coal's patch of 4 corners, points = "face"), two points
# of its back face slide on the fence y = {fence}, the fingertip corner slides up its left face.
# Made by tools/make_panda_face_push_scene_file.py from jampin.scenes.panda_face_push (whose
# inverse kinematics gives the configurations): [plan] is the hand at s = 0, [sweep] lists
# s = {s} m, each with its planned joint velocities and the joints that really move.

[scene]
name = "panda_face_push"
description = "the Panda pushes a flat box along a fence; the bottom face slides"
format = 1

[parameters]
mu_table = 0.3      # box-table friction
mu_fence = 0.2      # box-fence friction
mu_finger = 0.5     # box-fingertip friction
speed = 0.05        # [m/s] hand speed along its path (1, 0.3, 0)

[robot]
example_robot_data = "panda"

[[workpieces]]
name = "box"
shape = "box"
size = {size}
mass = {mass}

[[environment]]
name = "table"
shape = "halfspace"
normal = [0.0, 0.0, 1.0]
offset = 0.0

# Rows: 3 (the sliding face) + 2 (fence) + 1 (fingertip) = 6 box coordinates.
[[contact_pairs]]
name = "table"
a = "table"
b = "box"
mu = "mu_table"
mode = "sliding"
points = "face"

[[contacts]]
name = "fingertip"
kind = "vertex-face"
vertex_body = "panda_leftfinger"
vertex = {tip}
face_body = "box"
face_normal = [-1.0, 0.0, 0.0]
face_point = [{back}, 0.0, 0.0]
mode = "sliding"
mu = "mu_finger"
touch_tolerance = 1e-7
{fences}
[roles]
{roles}

[analysis]
touch_tolerance = 1e-7

"""

FENCE = """
[[contacts]]
name = "fence_{side}"
kind = "vertex-face"
vertex_body = "box"
vertex = [{x}, {y}, {z}]
face_body = "universe"
face_normal = [0.0, -1.0, 0.0]
face_point = [0.0, {fence}, 0.0]
mode = "sliding"
mu = "mu_fence"
touch_tolerance = 1e-7
"""


def main() -> None:
    scene = panda_face_push(speed=SPEED)
    world = panda_push_world(BOX)
    half = 0.5 * np.array(BOX.size)
    tip = fingertip_in_finger(world, fingertip_in_hand(world))
    fences = "".join(
        FENCE.format(side=side, x=x, y=half[1], z=0.01 - half[2], fence=FENCE_Y)
        for side, x in (("back", -half[0]), ("front", half[0]))
    )
    roles = {n: r.value for n, r in scene.analyzer.partition.joint_roles.items() if not n.startswith("box")}
    text = HEADER.format(
        fence=FENCE_Y, s=", ".join(f"{s:g}" for s in S_VALUES), size=list(BOX.size), mass=BOX.mass,
        tip=[float(x) for x in tip], back=-half[0], fences=fences,
        roles="\n".join(f'{name} = "{role}"' for name, role in roles.items()),
    )
    start = scene.plan(0.0)
    text += f"[plan]\nq = {[float(x) for x in start.q]!r}\nv = {velocities(start.v_plan)}\n"
    text += f"jammed = {jammed(start)}\n\n[sweep]\nconfigurations = [\n"
    for s in S_VALUES:
        point = scene.plan(float(s))
        text += f"  {{ q = {[float(x) for x in point.q]!r}, v = {velocities(point.v_plan)}, jammed = {jammed(point)} }},\n"
    text += "]\n"
    path = Path(__file__).resolve().parent.parent / "jampin" / "scenes" / "files" / "panda_face_push.toml"
    path.write_text(text)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
