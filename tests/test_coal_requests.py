"""coal queries in jampin depend on the configuration alone, not on the queries before them."""

from __future__ import annotations

import warnings

import coal
import numpy as np
import pinocchio as pin

from jampin.files.scene_file import load, resolve
from jampin.geometry.coal_requests import geometry_data


def _penetrating_pair() -> pin.GeometryModel:
    geometry = pin.GeometryModel()
    geometry.addGeometryObject(pin.GeometryObject("a", 0, pin.SE3.Identity(), coal.Cylinder(0.3, 1.0)))
    geometry.addGeometryObject(pin.GeometryObject("b", 0, pin.SE3.Identity(), coal.Capsule(0.2, 0.7)))
    geometry.addCollisionPair(pin.CollisionPair(0, 1))
    return geometry


def _distances_after_another_query(make) -> set[float]:
    """The distance at one fixed placement, each time after a query at a random other one."""
    geometry, rng = _penetrating_pair(), np.random.default_rng(3)
    fixed = pin.SE3(pin.exp3(np.array([0.3, 1.1, -0.4])), np.array([0.3, 0.2, 0.55]))
    found = set()
    for _ in range(30):
        data = make(geometry)
        data.oMg[0] = pin.SE3.Identity()
        for placement in (pin.SE3(pin.exp3(rng.normal(size=3)), rng.normal(size=3) * 0.6), fixed):
            data.oMg[1] = placement
            distance = pin.computeDistance(geometry, data, 0).min_distance
        found.add(distance)
    return found


def test_the_distance_at_a_placement_does_not_depend_on_the_query_before_it():
    assert len(_distances_after_another_query(geometry_data)) == 1
    # Pinocchio's own GeometryData starts GJK from the previous answer: many values (~1e-6 apart).
    assert len(_distances_after_another_query(pin.GeometryData)) > 1


def test_the_bound_geometry_contacts_use_history_free_requests():
    analyzer = load(resolve("panda_push")).build().analyzer
    datas = [
        value
        for source in analyzer.bound_contacts
        for value in _reachable(source)
        if isinstance(value, pin.GeometryData)
    ]
    assert datas, "the panda scene binds coal geometry"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        for data in datas:
            for request in (*data.distanceRequests, *data.collisionRequests):
                assert not request.enable_cached_gjk_guess
                assert request.gjk_initial_guess == coal.GJKInitialGuess.DefaultGuess


def _reachable(value, depth: int = 0):
    """Objects reachable from ``value`` through attributes and closures (a few levels)."""
    yield value
    if depth > 4:
        return
    children = list(getattr(value, "__dict__", {}).values())
    for cell in getattr(value, "__closure__", None) or ():
        children.append(cell.cell_contents)
    for name in getattr(type(value), "__dataclass_fields__", {}):
        children.append(getattr(value, name))
    for child in children:
        if isinstance(child, (pin.GeometryData, pin.GeometryModel)) or hasattr(child, "__dict__") or callable(child):
            yield from _reachable(child, depth + 1)
