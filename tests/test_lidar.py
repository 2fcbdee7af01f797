"""The lidar: obstacle edges, hand-made courses, and Box2D's own ray casts on its courses."""

import numpy as np
import pytest

from bipedal_mj.constants import LIDAR_RANGE, TERRAIN_HEIGHT, TERRAIN_LENGTH, TERRAIN_STEP
from bipedal_mj.lidar import RAY_ANGLES, Lidar, box_edges
from bipedal_mj.terrain import Terrain
from tests.conftest import requires_box2d


def flat(boxes=()) -> Terrain:
    x = np.arange(TERRAIN_LENGTH) * TERRAIN_STEP
    return Terrain(x, np.full(TERRAIN_LENGTH, TERRAIN_HEIGHT), np.asarray(boxes).reshape(-1, 4))


def cast(terrain: Terrain, x: float, y: float) -> np.ndarray:
    lidar = Lidar(1)
    lidar.reset(0, terrain)
    return lidar.cast(np.array([x]), np.array([y]), np.array([0]))[0]


def test_box_edges_are_the_four_sides_in_order():
    edges = box_edges(np.array([[10.0, 0.0, 11.0, 1.0], [2.0, 3.0, 5.0, 7.0]]))
    assert edges.shape == (2, 4, 4)
    np.testing.assert_array_equal(
        edges[0],
        [[10, 0, 11, 0], [11, 0, 11, 1], [11, 1, 10, 1], [10, 1, 10, 0]],  # bottom right top left
    )
    np.testing.assert_array_equal(edges[1, 2], [5, 7, 2, 7])
    # Every edge is axis-aligned and starts where the one before it ends.
    ends = edges[:, :, 2:]
    np.testing.assert_array_equal(edges[:, :, :2], np.roll(ends, 1, axis=1))


def test_straight_down_ray_sees_a_box_top_and_a_forward_ray_its_near_face():
    ground = TERRAIN_HEIGHT
    x = 20.0
    # A box under the hull, its top 1.0 below the hull: ray 0 (straight down) stops there.
    top = ground + 1.0
    under = flat([[x - 0.5, ground, x + 0.5, top]])
    assert cast(under, x, top + 1.0)[0] == pytest.approx(1.0 / LIDAR_RANGE)
    # A tall wall 2.0 ahead: the last ray (1.35 rad from down) meets its left face first.
    wall = flat([[x + 2.0, ground, x + 3.0, ground + 10.0]])
    angle = RAY_ANGLES[-1]
    y = ground + 1.0
    expected = 2.0 / np.sin(angle) / LIDAR_RANGE
    fractions = cast(wall, x, y)
    assert fractions[-1] == pytest.approx(expected)
    # The rays that fall steeply reach the ground before the wall, as on flat ground.
    np.testing.assert_allclose(fractions[:5], cast(flat(), x, y)[:5])


def test_a_box_the_hull_is_inside_is_not_seen_as_box2d_polygons_are_not():
    x, ground = 20.0, TERRAIN_HEIGHT
    around = flat([[x - 1.0, ground, x + 1.0, ground + 3.0]])
    np.testing.assert_allclose(cast(around, x, ground + 1.0), cast(flat(), x, ground + 1.0))


@requires_box2d
@pytest.mark.parametrize("hardcore", [False, True], ids=["normal", "hardcore"])
def test_lidar_equals_box2d_raycast_along_its_courses(hardcore):
    from comparison.lidar import TOLERANCE, lidar_agreement

    check = lidar_agreement(hardcore, seeds=list(range(6)), per_course=100)
    assert check.positions == 6 * 100 * 2
    assert check.within == check.positions, (
        f"{check.positions - check.within} points disagree; worst ray off by "
        f"{check.worst:.3g} at (seed, x, y) = {check.worst_at}"
    )
    assert check.worst <= TOLERANCE
