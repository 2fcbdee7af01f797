"""BipedalWalker-v3's 10-ray lidar, cast against the course's geometry in compiled code.

Box2D casts each ray against the terrain's edge shapes and obstacle polygons and reports the
fraction of LIDAR_RANGE to the closest hit. This does the same, for many walkers at once:
each ray against the ground segments ahead of it and the edges of nearby obstacle boxes, in one
numba kernel over the walkers (compiled on first use, cached on disk). It needs no MuJoCo geoms,
so the physics only holds the ground that the walker can touch.
"""

from __future__ import annotations

import numba
import numpy as np

from bipedal_mj.constants import LIDAR_RANGE, N_LIDAR, TERRAIN_STEP
from bipedal_mj.terrain import Terrain

# Ray i leaves the hull at 1.5 * i / 10 rad from straight down toward the front, fixed in the
# world frame: it does not tilt with the hull.
RAY_ANGLES = 1.5 * np.arange(N_LIDAR) / N_LIDAR
RAY_DIRECTIONS = np.stack(
    [np.sin(RAY_ANGLES), np.zeros(N_LIDAR), -np.cos(RAY_ANGLES)], axis=1
)  # (N_LIDAR, 3) in MuJoCo's x-y-z, unit length
_DX, _DY = RAY_DIRECTIONS[:, 0] * LIDAR_RANGE, RAY_DIRECTIONS[:, 2] * LIDAR_RANGE  # ray ends
# Ground segments a ray can reach: from the one under the hull to LIDAR_RANGE ahead.
_N_SEGMENTS = int(np.ceil(LIDAR_RANGE / TERRAIN_STEP)) + 1


class Lidar:
    """Lidar fractions for ``n`` walkers, each on its own course (set by ``reset``)."""

    def __init__(self, n: int) -> None:
        self._ground_y: np.ndarray | None = None  # (n, TERRAIN_LENGTH) polyline heights
        self._boxes = np.zeros((n, 0, 4))  # (n, most boxes, 4), sorted by x_min
        self._edges = np.zeros((n, 0, 4, 4))  # their edges, box_edges(boxes)
        self._n_boxes = np.zeros(n, dtype=np.int64)
        self._n = n

    def reset(self, i: int, terrain: Terrain) -> None:
        if self._ground_y is None:
            self._ground_y = np.zeros((self._n, len(terrain.y)))
        self._ground_y[i] = terrain.y
        boxes = terrain.boxes[np.argsort(terrain.boxes[:, 0], kind="stable")]
        if len(boxes) > self._boxes.shape[1]:  # room for this course's boxes in every row
            grow = ((0, 0), (0, len(boxes) - self._boxes.shape[1]))
            self._boxes = np.pad(self._boxes, (*grow, (0, 0)))
            self._edges = np.pad(self._edges, (*grow, (0, 0), (0, 0)))
        self._boxes[i, : len(boxes)] = boxes
        self._edges[i, : len(boxes)] = box_edges(boxes)
        self._n_boxes[i] = len(boxes)

    @property
    def course(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(ground heights, boxes, their edges, box counts): what ``cast_row`` reads."""
        assert self._ground_y is not None, "reset() every walker before casting"
        return self._ground_y, self._boxes, self._edges, self._n_boxes

    def cast(self, x: np.ndarray, y: np.ndarray, ids: np.ndarray) -> np.ndarray:
        """Fractions of LIDAR_RANGE to the closest hit from each (x, y), (len(ids), N_LIDAR)."""
        assert self._ground_y is not None, "reset() every walker before casting"
        out = np.empty((len(ids), N_LIDAR))
        x, y = np.ascontiguousarray(x, dtype=np.float64), np.ascontiguousarray(y, dtype=np.float64)
        ids = np.asarray(ids, dtype=np.int64)
        _cast(x, y, ids, self._ground_y, self._boxes, self._edges, self._n_boxes, out)
        return out


def box_edges(boxes: np.ndarray) -> np.ndarray:
    """The 4 edges of each (x_min, y_min, x_max, y_max) box, (n, 4, 4) as (ax, ay, bx, by).

    Counter-clockwise from the bottom left corner, as Box2D's fixtures list their vertices.
    """
    x0, y0, x1, y1 = boxes.T
    return np.stack(
        [
            np.stack([x0, y0, x1, y0], axis=-1),  # bottom
            np.stack([x1, y0, x1, y1], axis=-1),  # right
            np.stack([x1, y1, x0, y1], axis=-1),  # top
            np.stack([x0, y1, x0, y0], axis=-1),  # left
        ],
        axis=1,
    )


@numba.njit(cache=True)
def _cast(x, y, ids, ground_y, boxes, edges, n_boxes, out):  # pragma: no cover (compiled)
    for row in range(len(ids)):
        cast_row(x[row], y[row], ids[row], ground_y, boxes, edges, n_boxes, out[row])


@numba.njit(cache=True, inline="always")
def cast_row(x, y, i, ground_y, boxes, edges, n_boxes, out):  # pragma: no cover (compiled)
    """Walker ``i``'s N_LIDAR fractions from (x, y) into ``out``, on the arrays of ``course``."""
    n_vertices = ground_y.shape[1]
    # From the segment under the hull on, as far as the rays reach.
    first = min(max(int(x // TERRAIN_STEP), 0), n_vertices - 2)
    for k in range(N_LIDAR):
        dx, dy = _DX[k], _DY[k]
        t = 1.0
        for s in range(first, first + _N_SEGMENTS):
            a, b = min(s, n_vertices - 1), min(s + 1, n_vertices - 1)
            ax, bx = a * TERRAIN_STEP, b * TERRAIN_STEP
            t = min(t, _hit(x, y, dx, dy, ax, ground_y[i, a], bx, ground_y[i, b]))
        for j in range(n_boxes[i]):
            x0, y0, x1, y1 = boxes[i, j, 0], boxes[i, j, 1], boxes[i, j, 2], boxes[i, j, 3]
            if x0 > x + LIDAR_RANGE:
                break  # sorted by x_min: none further on is in reach
            if x1 < x:
                continue  # behind the hull, out of every ray's reach
            if x0 < x < x1 and y0 < y < y1:
                continue  # Box2D's polygon cast misses a polygon the ray starts inside
            for e in edges[i, j]:
                t = min(t, _hit(x, y, dx, dy, e[0], e[1], e[2], e[3]))
        out[k] = t


@numba.njit(cache=True, inline="always")
def _hit(x, y, dx, dy, ax, ay, bx, by):  # pragma: no cover (compiled)
    """Fraction along the ray (x, y) -> (x + dx, y + dy) to segment a-b, or 1.0 if it misses."""
    ex, ey = bx - ax, by - ay
    px, py = ax - x, ay - y
    # Ray (x, y) + t d meets segment a + u e where t = (p x e) / (d x e), u = (p x d) / (d x e).
    denom = dx * ey - dy * ex
    t_num, u_num = px * ey - py * ex, px * dy - py * dx
    # 0 <= t, u <= 1 without dividing: same sign as denom, and no larger than it.
    sign = np.sign(denom)
    t_num, u_num, denom = t_num * sign, u_num * sign, denom * sign
    if 0.0 <= t_num <= denom and 0.0 <= u_num <= denom and denom > 0:
        return t_num / denom
    return 1.0
