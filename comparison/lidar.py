"""The lidar against Box2D's own ``world.RayCast``, on the same courses at the same points.

Box2D's BipedalWalker-v3 casts each ray with a callback that keeps the closest hit on fixtures
whose ``categoryBits & 1`` (the terrain: ground edges and hardcore's obstacle polygons). Here the
same callback casts from hull positions along a course, and ``bipedal_mj.lidar`` casts from the
same points on the course drawn from the same seed.
"""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
import numpy as np

from bipedal_mj.constants import LIDAR_RANGE
from bipedal_mj.lidar import RAY_ANGLES, Lidar
from bipedal_mj.terrain import generate_terrain
from comparison.common import md_table

TOLERANCE = 1e-3  # Box2D works in float32
HEIGHTS = (1.0, 1.8)  # above the ground under the hull: walking, and a hull high over a pit


def box2d_lidar(world, x: float, y: float) -> np.ndarray:
    """Box2D's 10 lidar fractions from (x, y), cast as BipedalWalker-v3's step casts them."""
    import Box2D

    class Closest(Box2D.b2.rayCastCallback):
        fraction = 1.0

        def ReportFixture(self, fixture, point, normal, fraction):  # noqa: N802 (Box2D's name)
            if (fixture.filterData.categoryBits & 1) == 0:
                return -1
            self.fraction = fraction
            return fraction  # clip the ray there, so only closer hits are reported

    out = np.ones(len(RAY_ANGLES))
    for k, angle in enumerate(RAY_ANGLES):
        ray = Closest()
        end = (x + np.sin(angle) * LIDAR_RANGE, y - np.cos(angle) * LIDAR_RANGE)
        world.RayCast(ray, (x, y), end)
        out[k] = ray.fraction
    return out


@dataclass(frozen=True)
class LidarAgreement:
    """Both lidars at ``positions`` points of each course: worst ray error, points within."""

    hardcore: bool
    positions: int
    within: int  # points where all 10 rays agree within TOLERANCE
    worst: float  # largest |Box2D - ours| over every ray
    worst_at: tuple[int, float, float]  # (seed, x, y) of the worst ray

    @property
    def fraction(self) -> float:
        return self.within / self.positions


def lidar_agreement(
    hardcore: bool, seeds: list[int], per_course: int = 150, heights=HEIGHTS
) -> LidarAgreement:
    """Cast both lidars from ``per_course`` points evenly along each seed's course, at each of
    ``heights`` above the ground polyline."""
    box2d = gym.make("BipedalWalker-v3", hardcore=hardcore).unwrapped
    within, total, worst, worst_at = 0, 0, 0.0, (seeds[0], 0.0, 0.0)
    for seed in seeds:
        box2d.reset(seed=seed)
        terrain = generate_terrain(gym.utils.seeding.np_random(seed)[0], hardcore)
        lidar = Lidar(1)
        lidar.reset(0, terrain)
        xs = np.linspace(terrain.x[1], terrain.x[-1] - 1.0, per_course)
        for height in heights:
            ys = np.interp(xs, terrain.x, terrain.y) + height
            ours = lidar.cast(xs, ys, np.zeros(per_course, dtype=np.int64))
            for k in range(per_course):
                error = np.abs(box2d_lidar(box2d.world, xs[k], ys[k]) - ours[k]).max()
                within += bool(error <= TOLERANCE)
                total += 1
                if error > worst:
                    worst, worst_at = float(error), (seed, float(xs[k]), float(ys[k]))
    box2d.close()
    return LidarAgreement(hardcore, total, within, worst, worst_at)


def section(seeds: list[int]) -> tuple[str, list[LidarAgreement]]:
    """Markdown of the lidar check on normal and hardcore courses, and its findings."""
    checks = [lidar_agreement(hardcore, seeds) for hardcore in (False, True)]
    rows = [
        [
            "hardcore" if c.hardcore else "normal",
            str(c.positions),
            f"{c.within} ({c.fraction:.1%})",
            f"{c.worst:.1e}",
        ]
        for c in checks
    ]
    text = "\n".join(
        [
            f"The lidar against Box2D's `world.RayCast` (BipedalWalker-v3's callback: closest hit "
            f"on the terrain's fixtures), on the courses of seeds {seeds[0]}-{seeds[-1]}, from "
            f"points evenly along each course at {' and '.join(map(str, HEIGHTS))} above the "
            f"ground. *Within*: points where all 10 rays agree within {TOLERANCE:g}.",
            "",
            md_table(["courses", "points", "within", "worst ray error"], rows),
        ]
    )
    return text, checks
