"""The compiled pipeline's stages, one by one, against the numpy reference's.

:mod:`jampin.analysis.pipeline_kernel` runs the stages of
:func:`jampin.analysis.stacked_analysis.analyze_stack` in the same order under the same
names. Here each kernel stage runs alone on one configuration of a bundled scene, fed with
the reference's own arrays (:func:`jampin.analysis.stacked_analysis.configuration_view`),
and its output is compared with what the reference computed at that stage: the constraint
rows and column sizes, E_J after the still joints, the velocity, the slip, ``[Φ | Φʸᶻ]``,
the intensities, efforts and jamming matrix, and the cone test. Agreement to 1e-12 of each
array's size; booleans exactly.
"""

from __future__ import annotations

import numpy as np
import pytest

import jampin.scenes
from jampin.analysis import pipeline_kernel as stages
from jampin.analysis.compiled_analysis import CompiledPipeline
from jampin.analysis.stacked_analysis import configuration_view

SCENES = ["block_in_palm", "peg_in_hole", "stacked_boxes", "panda_push", "allegro_ball"]


def close(ours: np.ndarray, theirs: np.ndarray) -> bool:
    scale = max(float(np.abs(theirs).max(initial=0.0)), 1e-300)
    return bool(np.abs(np.asarray(ours) - theirs).max(initial=0.0) <= 1e-12 * scale)


def stable_points(scene, count: int = 6):
    """Plan points of ``scene`` whose reference analysis passes conditions 1 and 2, with it."""
    lo, hi = scene.default_range
    found = []
    for s in np.linspace(lo, hi, 4 * count):
        point = scene.plan(float(s))
        result = scene.analyzer.analyze(point.q, point.v_plan, point.tau, point.jammed)
        if result.failure is None or result.failure.condition == 3:
            found.append((point, result))
    assert found, f"{scene.name}: no configuration passes conditions 1 and 2"
    return found[:count]


@pytest.mark.parametrize("name", SCENES)
def test_each_kernel_stage_equals_its_numpy_twin(name):
    scene = getattr(jampin.scenes, name)()
    analyzer = scene.analyzer
    assert analyzer.compiled, analyzer.reference_reason
    setup = analyzer.setup
    pipeline = CompiledPipeline(setup)
    row_contact, row_kind, sliding, normal_row, rolling, tangent_rows, mu = pipeline.layout_arrays
    one, two = pipeline.one, pipeline.two
    sizes, limits, offsets = pipeline.sizes, pipeline.limits, pipeline.offsets
    m, k, nv, n_y, n_c = (int(sizes[i]) for i in (stages.M, stages.K, stages.NV, stages.N_Y, stages.N_C))
    planar = bool(sizes[stages.PLANAR])
    plane = limits[stages.PLANE : stages.PLANE + 3].copy()
    n_one, n_two = len(one), len(two)
    positions = list(setup.position_labels)
    for point, result in stable_points(scene):
        view = configuration_view(setup, point.q, result.sliding_directions)
        jac, normal = view.jacobians[0], view.normals[0]
        v_two = analyzer.planned_velocities(point.v_plan)
        tau_one = analyzer.efforts(point.tau)

        # placement: no contact leaves the plane
        assert not (planar and stages.leaves_plane(jac, normal, plane))

        # constraint rows A and the column sizes ‖D_k[:, j]‖
        directions, constraints = np.empty((m, 3)), np.empty((m, nv))
        column_norms = np.empty((k, nv))
        stages.constraint_stage(jac, normal, row_contact, row_kind, planar, plane, directions,
                                constraints, column_norms)
        assert close(constraints, view.constraints[0]) and close(column_norms, view.column_norms[0])

        # E_J after the still joints: the reference's jammed joints
        keep = v_two != 0.0
        if point.jammed is not None and not isinstance(point.jammed, str):
            keep &= analyzer.policy_of(point.jammed)[1]
        assert stages.moving_stage(column_norms, v_two, keep, two, limits[stages.MOVING], np.empty(n_two))
        assert {positions[i].split(":")[0] for i in np.flatnonzero(keep)} >= set(result.jammed_joints)

        # condition 1: the derived velocity
        reach, other, velocity = np.empty(n_one), np.empty(n_one), np.empty(nv)
        kinematic = stages.condition_one(
            constraints, column_norms, v_two, one, two, limits[stages.SINGULAR], reach,
            np.empty((n_one, n_one)), np.empty((n_one, 1)), np.empty((n_one, 1)), other,
            np.empty((n_one, n_one)), np.empty((n_one, 1 + n_one)), velocity,
        )
        assert kinematic > 0.0 and close(reach, view.reach[0]) and close(velocity, result.velocity)
        assert kinematic == pytest.approx(result.conditioning.kinematics, rel=1e-9)

        # the slip of the sliding contacts
        slip = np.zeros((k, 3))
        assert not stages.slip_stage(jac, normal, velocity, column_norms, sliding, limits[stages.SLIP],
                                     slip, np.empty(3))
        assert close(slip, result.sliding_directions)

        # [Φ | Φʸᶻ], z columns in difference form
        wrenches = np.empty((nv, m + n_c))
        stages.wrench_stage(jac, normal, directions, row_contact, sliding, normal_row, mu, slip, n_y,
                            planar, wrenches, np.empty(3))
        assert close(wrenches, view.wrenches[0])

        # condition 2: intensities, efforts, X E_J M
        solution, row = np.empty((n_one, 1 + n_c)), np.full(int(offsets.max()) + n_two * (n_c + 1) + 1, np.nan)
        noise, normalized = np.zeros(n_two, dtype=bool), np.empty((n_two, n_c))
        static, finite = stages.condition_two(
            wrenches, view.gravity[0], tau_one, v_two, keep, one, two, reach, limits[stages.SINGULAR],
            kinematic, limits[stages.ZERO_ROW], np.empty((n_one, m)), np.empty((n_one, 1 + n_c)),
            solution, other, np.empty((n_one, n_one)), np.empty((n_one, 1 + n_c + n_one)),
            np.empty(n_c), row, offsets, noise, normalized,
        )
        assert static > 0.0 and finite
        assert static == pytest.approx(result.conditioning.statics, rel=1e-9)
        assert close(solution[:, 0], result.intensities)
        assert close(row[offsets[3] : offsets[3] + n_two], result.position_efforts)
        values = row[offsets[4] : offsets[4] + n_two * n_c].reshape(n_two, n_c)
        matrix = result.jamming_matrix
        for label, reference_row in zip(matrix.rows, matrix.values):
            assert close(values[positions.index(label)], reference_row), label

        # condition 3: the cones
        pulls, outside = np.zeros(k, dtype=bool), np.zeros(k, dtype=bool)
        margin = limits[stages.CONE_TOLERANCE] * np.abs(solution[:, 0]).max()
        failed = stages.condition_three(solution[:, 0].copy(), normal_row, rolling, tangent_rows, mu, margin,
                                        pulls, outside)
        assert failed == (result.failure is not None)
