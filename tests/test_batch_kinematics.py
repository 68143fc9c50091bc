"""The batched path's Pinocchio numbers are Pinocchio's per-configuration numbers, bit for bit.

The compiled batch takes g(q) from ``pin.rneaInParallel`` over the whole batch and the slot
joints' placements through references into its Data; both must give exactly what the
per-configuration calls give (``computeGeneralizedGravity``, ``data.oMi[j].homogeneous``).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import jampin.scenes
from jampin.analysis.pipeline_kernel import CLEAR

SCENES = ["block_in_palm", "peg_in_hole", "stacked_boxes", "allegro_ball", "panda_push", "panda_peg_in_hole"]


def configurations(scene, count: int = 64) -> np.ndarray:
    lo, hi = scene.default_range
    return np.array([scene.plan(float(s)).q for s in np.linspace(lo, hi, count)])


@pytest.mark.parametrize("name", SCENES)
def test_batch_gravity_is_computed_generalized_gravity(name):
    scene = getattr(jampin.scenes, name)()
    analyzer = scene.analyzer
    qs = configurations(scene)
    data = analyzer.model.createData()
    expected = np.array([pin.computeGeneralizedGravity(analyzer.model, data, q) for q in qs])
    batched = analyzer._pipeline._gravity(analyzer.setup, qs)
    assert batched.tobytes() == expected.tobytes()  # signs of zeros included
    fortran = analyzer._pipeline._gravity(analyzer.setup, np.asfortranarray(qs))  # any input layout
    assert fortran.tobytes() == expected.tobytes()


@pytest.mark.parametrize("name", ["block_in_palm", "peg_in_hole", "stacked_boxes"])
def test_batch_placements_follow_the_data(name):
    """The rigid batch's Jacobians and placements at each configuration, not at the last one."""
    scene = getattr(jampin.scenes, name)()
    analyzer = scene.analyzer
    pipeline = analyzer._pipeline
    qs = configurations(scene, 16)
    status = np.zeros(len(qs), dtype=np.int8)
    world, placements, _ = pipeline._pinocchio(analyzer.setup, qs, True, status, pipeline.kernels()[0])
    assert (status == CLEAR).all()
    data = analyzer.model.createData()
    for i, q in enumerate(qs):
        pin.computeJointJacobians(analyzer.model, data, q)
        assert world[i].tobytes() == np.ascontiguousarray(data.J).tobytes()
        for slot, joint in pipeline.slots:
            assert placements[i, slot].tobytes() == data.oMi[joint].homogeneous.tobytes()


def test_a_copied_analyzer_reads_its_own_data():
    """The references into a Data are not copied with an analyzer: a copy analyses its own configurations."""
    import copy

    scene = jampin.scenes.block_in_palm()
    original = scene.analyzer
    twin = copy.deepcopy(original)
    qs = configurations(scene, 12)
    speed = {"finger_joint": -1.0}
    assert original.analyze_batch(qs, speed).buffer.tobytes() == twin.analyze_batch(qs, speed).buffer.tobytes()
    assert twin.analyze_batch(qs[::-1], speed).buffer.tobytes() == original.analyze_batch(qs[::-1], speed).buffer.tobytes()
    for q in qs[:3]:
        ours, theirs = original.analyze(q, speed), twin.analyze(q, speed)
        assert ours.velocity.tobytes() == theirs.velocity.tobytes() and ours.verdict == theirs.verdict
