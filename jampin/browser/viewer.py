"""The interactive view in the browser: ``jampin view SCENE`` and ``jampin.view(...)``.

Built on viser through Pinocchio's own
``pinocchio.visualize.ViserVisualizer``, which draws the model's visual and
collision geometry (meshes included) and moves it with ``display(q)``; jampin
adds the contacts and the controls. The page is served on 127.0.0.1 only, to
same-origin requests with the session's token (:mod:`jampin.browser.guard`).

At each slider position the view shows the configuration, each contact as a
ball coloured by the verdict there (larger where a failed stability condition
names it), its normal (the force on body B, black), its friction cone (in the
verdict's colour, half-angle atan μ) and, for sliding contacts, the sliding
direction of B relative to A (blue). Everything the slider shows is computed
before serving (:mod:`jampin.browser.frames`), so moving it only sends new poses
and colours. Needs the optional extra ``view`` (``pip install 'jampin[view]'``).
"""

from __future__ import annotations

import contextlib
import io
import math
import threading
import time
from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from jampin.browser.frames import ViewFrames
from jampin.browser.guard import Guard, start_guarded
from jampin.browser.panel import (
    NORMAL_RGB,
    SLIDE_RGB,
    VERDICT_RGB,
    legend_html,
    slider_for,
    status_html,
    text_html,
)
from jampin.browser.scene import (
    ViewGeometry,
    camera_pose,
    cone_mesh,
    scene_points,
    slab_pose,
    turn_z_to,
    up_axis,
)
from jampin.contacts.contact import Mode
from jampin.exceptions import InputError, ViewerUnavailableError
from jampin.plots.scene_plots import skeleton_segments

HOST = "127.0.0.1"
FOV = math.radians(45.0)
LIGHTING = ("plain", "environment")


def viser_modules():
    """viser and Pinocchio's ViserVisualizer, or a :class:`ViewerUnavailableError`."""
    try:
        import viser
    except ImportError:
        raise ViewerUnavailableError("viser") from None
    from pinocchio.visualize import ViserVisualizer

    return viser, ViserVisualizer


class Viewer:
    """A scene served to the browser, with a slider along its frames.

    Args:
        frames: what each slider position shows.
        model: the model the frames' configurations belong to.
        geometry: the bodies to draw.
        title: shown at the top of the control panel.
        plane: normal of the plane of a planar analysis (the camera looks across it), or None.
        port: TCP port on 127.0.0.1 (0, the default: any free port; a busy port: the next free one).
        fps: positions per second when playing.
        lighting: ``"plain"`` (lamps: a sky-to-ground fill and the default lights) or
            ``"environment"`` (image-based lighting, glossier; a browser without a GPU
            then needs 10–20 s more for the first frame).

    Attributes:
        server: the ``viser.ViserServer`` (its scene and GUI handles hold the state).
        guard: the session's token and origin checks (:class:`~jampin.browser.guard.Guard`).
        index: the slider position shown, in ``range(len(frames))``.
    """

    def __init__(
        self,
        frames: ViewFrames,
        model: pin.Model,
        geometry: ViewGeometry,
        title: str,
        plane: np.ndarray | None = None,
        port: int = 0,
        fps: float = 10.0,
        lighting: str = "plain",
    ) -> None:
        check_options(port, fps, lighting)
        viser, visualizer_class = viser_modules()
        self.frames, self.model, self.geometry, self.plane = frames, model, geometry, plane
        self.fps = float(fps)
        self.index = 0
        self._lock = threading.RLock()
        self._playing = threading.Event()
        self._closed = threading.Event()
        self.guard = Guard()
        with contextlib.redirect_stdout(io.StringIO()):  # viser's banner; the caller prints the URL
            self.server = start_guarded(
                self.guard, lambda: viser.ViserServer(host=HOST, port=port, label=title, verbose=False)
            )
        try:
            self._build(visualizer_class, title, plane, lighting)
        except BaseException:
            self.server.stop()
            raise
        self._player = threading.Thread(target=self._play_loop, daemon=True)
        self._player.start()

    def _build(self, visualizer_class, title: str, plane: np.ndarray | None, lighting: str) -> None:
        """Fill the scene and the panel; show position 0."""
        server, frames, model, geometry = self.server, self.frames, self.model, self.geometry
        server.gui.configure_theme(show_share_button=False, control_width="medium")
        up = up_axis(model)
        server.scene.set_up_direction(tuple(up))
        server.scene.configure_default_lights(True, cast_shadow=False)  # shadows: slow, no help
        if lighting == "plain":  # lamps only: a sky-to-ground fill instead of the environment map
            server.scene.configure_environment_map(None)
            server.scene.add_light_hemisphere(
                "/lights/fill", sky_color=(255, 255, 255), ground_color=(110, 110, 120),
                intensity=2.2, wxyz=turn_z_to(up)[0],
            )
        drawn = geometry.visual if geometry.visual is not None else geometry.collision
        everything = np.vstack(
            [scene_points(model, frames.q[0], drawn), frames.points.reshape(-1, 3)]
        )
        position, target, self.radius = camera_pose(everything, up, plane, FOV)
        self.views = {"the whole scene": (position, target)}
        if len(frames.contact_names):
            self.views["the contacts"] = None  # where the contacts are when asked
        server.initial_camera.fov = FOV
        server.initial_camera.position = tuple(position)
        server.initial_camera.look_at = tuple(target)
        server.initial_camera.up = tuple(up)
        spread = np.ptp(frames.points.reshape(-1, 3), axis=0).max() if frames.points.size else 0.0
        self.length = max(0.3 * float(spread), 0.08 * self.radius)
        # Without URDF visuals the collision objects are drawn in the visual layer.
        self.visualizer = visualizer_class(model, geometry.collision, drawn)
        self.visualizer.initViewer(viewer=server)
        self.visualizer.loadViewerModel(rootNodeName="/robot")
        self._add_slabs(target)
        self._add_contacts()
        self._add_gui(title)
        self.show(0)

    # -- scene ------------------------------------------------------------------------------

    def _add_slabs(self, centre: np.ndarray) -> None:
        scene, size = self.server.scene, 3.0 * self.radius
        thickness = 0.02 * self.radius
        for slab in self.geometry.slabs:
            position, wxyz = slab_pose(slab, centre, thickness)
            scene.add_box(
                f"/world/{slab.name}",
                dimensions=(size, size, thickness),
                color=tuple(np.round(np.array(slab.colour[:3]) * 255).astype(int)),
                opacity=slab.colour[3],
                position=position,
                wxyz=wxyz,
            )

    def _add_contacts(self) -> None:
        scene, frames, length = self.server.scene, self.frames, self.length
        k = len(frames.contact_names)
        self.balls, self.cones, self.labels = [], [], []
        for c, name in enumerate(frames.contact_names):
            self.balls.append(scene.add_icosphere(f"/contacts/{c}/point", radius=0.15 * length))
            vertices, faces = cone_mesh(float(frames.mu[c]), length)
            self.cones.append(
                scene.add_mesh_simple(
                    f"/contacts/{c}/cone", vertices, faces, opacity=0.35, side="double",
                    cast_shadow=False, receive_shadow=False,
                )
            )
            self.labels.append(
                scene.add_label(f"/contacts/{c}/label", name, font_screen_scale=0.8)
            )
        self.normals = scene.add_arrows(
            "/contacts/normals", np.zeros((k, 2, 3)), NORMAL_RGB,
            shaft_radius=0.03 * length, head_radius=0.08 * length, head_length=0.25 * length,
        )
        self.sliding = [c for c, mode in enumerate(frames.modes) if mode is Mode.SLIDING]
        self.slides = scene.add_arrows(
            "/contacts/sliding", np.zeros((max(len(self.sliding), 1), 2, 3)), SLIDE_RGB,
            shaft_radius=0.03 * length, head_radius=0.08 * length, head_length=0.25 * length,
            visible=bool(self.sliding),
        )
        self.skeleton = scene.add_line_segments(
            "/skeleton", np.zeros((1, 2, 3)), (128, 128, 128), thickness=0.004 * self.radius,
            visible=self.geometry.visual is None and self.geometry.collision.ngeoms == 0,
        )

    # -- controls ---------------------------------------------------------------------------

    def _add_gui(self, title: str) -> None:
        gui, frames = self.server.gui, self.frames
        self.status = gui.add_html("")
        self.slider = None
        if len(frames) > 1:
            self.slider = slider_for(gui, frames)
            self.slider.on_update(lambda event: self._render(frames.position(event.target.value)))
            self.play = gui.add_button("play", hint=f"step through the positions, {self.fps:g} per second")
            self.play.on_click(lambda _: self._toggle_play())
        if len(self.views) > 1:
            looks = gui.add_button_group("look at", tuple(self.views))
            looks.on_click(lambda event: self._look_at(event.client, event.target.value))
        options = gui.add_folder("show")
        with options:
            if self.geometry.visual is not None:
                visuals = gui.add_checkbox("visual meshes", True)
                visuals.on_update(lambda e: self._display("visual", e.target.value))
                collisions = gui.add_checkbox("collision geometry", False)
                collisions.on_update(lambda e: self._display("collision", e.target.value))
            skeleton = gui.add_checkbox("links as lines", self.skeleton.visible)
            skeleton.on_update(lambda e: self._show_skeleton(e.target.value))
            cones = gui.add_checkbox("friction cones", True)
            cones.on_update(lambda e: self._set_visible(self.cones, e.target.value))
            labels = gui.add_checkbox("contact names", True)
            labels.on_update(lambda e: self._set_visible(self.labels, e.target.value))
        gui.add_html(legend_html(self.geometry))
        with gui.add_folder("analysis at this position", expand_by_default=False):
            self.explanation = gui.add_html("")

    def _look_at(self, client, which: str) -> None:
        """Move ``client``'s camera (all clients' if None) to the view named ``which``."""
        position, target = self.views[which] or self._contact_view()
        clients = [client] if client is not None else list(self.server.get_clients().values())
        for each in clients:
            with each.atomic():
                each.camera.position, each.camera.look_at = tuple(position), tuple(target)

    def _contact_view(self) -> tuple[np.ndarray, np.ndarray]:
        """A camera position and target close around the contacts shown now."""
        points = self.frames.points[self.index]
        half = max(float(np.ptp(points, axis=0).max()), 2.0 * self.length)
        box = np.vstack([points.min(axis=0) - half, points.max(axis=0) + half])
        return camera_pose(box, up_axis(self.model), self.plane, FOV)[:2]

    def _display(self, which: str, shown: bool) -> None:
        with self._lock:
            if which == "visual":
                self.visualizer.displayVisuals(shown)
            else:
                self.visualizer.displayCollisions(shown)

    def _show_skeleton(self, shown: bool) -> None:
        with self._lock:
            self.skeleton.visible = shown
            if shown:
                self._update_skeleton(self.frames.q[self.index])

    def _set_visible(self, handles: Sequence, shown: bool) -> None:
        for handle in handles:
            handle.visible = shown

    def _toggle_play(self) -> None:
        if self._playing.is_set():
            self._playing.clear()
            self.play.label = "play"
        else:
            self._playing.set()
            self.play.label = "pause"

    def _play_loop(self) -> None:
        while not self._closed.is_set():
            if not self._playing.wait(0.2):
                continue
            self.show((self.index + 1) % len(self.frames))
            time.sleep(1.0 / self.fps)

    # -- state ------------------------------------------------------------------------------

    def contact_colours(self, i: int | None = None) -> np.ndarray:
        """RGB (0–255) of each contact ball at position ``i`` (default: the one shown), (k, 3)."""
        i = self.index if i is None else i
        return np.array([VERDICT_RGB[self.frames.verdicts[i]]] * len(self.frames.contact_names))

    def shown_colours(self) -> np.ndarray:
        """RGB (0–255) the server holds for each contact ball now, shape (k, 3)."""
        return np.array([np.asarray(ball.color, dtype=int) for ball in self.balls]).reshape(-1, 3)

    def show(self, i: int) -> None:
        """Show position ``i`` (and move the slider there)."""
        i = int(np.clip(i, 0, len(self.frames) - 1))
        if self.slider is not None and self.frames.position(self.slider.value) != i:
            self.slider.value = self.frames.slider_value(i)  # its callback renders
        else:
            self._render(i)

    def _render(self, i: int) -> None:
        """Draw position ``i``: the configuration, contacts, colours and text."""
        frames, length = self.frames, self.length
        with self._lock, self.server.atomic():
            self.index = i
            self.visualizer.display(frames.q[i])
            points, normals = frames.points[i], frames.normals[i]
            colour = VERDICT_RGB[frames.verdicts[i]]
            turns = turn_z_to(normals)
            for c, ball in enumerate(self.balls):
                ball.position = points[c]
                ball.color = colour
                ball.scale = 1.7 if frames.at_fault[i, c] else 1.0
                self.cones[c].position, self.cones[c].wxyz = points[c], turns[c]
                self.cones[c].color = colour
                self.labels[c].position = points[c] - 0.35 * length * normals[c]
            self.normals.points = np.stack([points, points + length * normals], axis=1)
            slides = frames.slides[i, self.sliding] if self.sliding else np.zeros((0, 3))
            if self.sliding and np.all(np.isfinite(slides)):
                base = points[self.sliding]
                self.slides.points = np.stack([base, base + length * slides], axis=1)
                self.slides.visible = True
            else:
                self.slides.visible = False
            if self.skeleton.visible:
                self._update_skeleton(frames.q[i])
            self.status.content = status_html(frames, i)
            self.explanation.content = text_html(frames.result(i).explain())

    def _update_skeleton(self, q: np.ndarray) -> None:
        data = self.model.createData()
        pin.forwardKinematics(self.model, data, q)
        pin.updateFramePlacements(self.model, data)
        segments = skeleton_segments(self.model, data)
        if segments:
            self.skeleton.points = np.array(segments)

    @property
    def url(self) -> str:
        """The page's address, ``http://127.0.0.1:PORT/TOKEN/`` (without the token: refused)."""
        return self.guard.url(HOST, self.server.get_port())

    def wait(self) -> None:
        """Serve until interrupted (Ctrl-C) or :meth:`close`."""
        try:
            while not self._closed.wait(0.5):
                pass
        except KeyboardInterrupt:
            pass
        finally:
            self.close()

    def close(self) -> None:
        """Stop serving."""
        if not self._closed.is_set():
            self._closed.set()
            self._playing.clear()
            self.server.stop()


def check_options(port: int, fps: float, lighting: str) -> None:
    """Refuse a port outside 0..65535, a non-positive fps or an unknown lighting (InputError)."""
    if not (isinstance(port, int) and 0 <= port <= 65535):
        raise InputError("port", f"must be an integer in 0..65535, got {port!r}")
    if not (isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0.0):
        raise InputError("fps", f"must be a positive number of positions per second, got {fps!r}")
    if lighting not in LIGHTING:
        raise InputError("lighting", f"{lighting!r} is not one of {list(LIGHTING)}")
