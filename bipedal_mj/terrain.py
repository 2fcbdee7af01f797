"""Procedural terrain, drawn exactly as Box2D's ``BipedalWalker._generate_terrain`` draws it.

The generator makes the same calls on ``np_random`` in the same order as Box2D (terrain, then the
clouds Box2D draws for its background), so one seed gives the same course and the same initial
push on both environments. The result is pure geometry; ``bipedal_mj.model`` turns it into geoms.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np

from bipedal_mj.constants import (
    INITIAL_RANDOM,
    SCALE,
    TERRAIN_GRASS,
    TERRAIN_HEIGHT,
    TERRAIN_LENGTH,
    TERRAIN_STARTPAD,
    TERRAIN_STEP,
)

GRASS, STUMP, STAIRS, PIT = range(4)
_N_STATES = 4  # Box2D's ``_STATES_``: integers(1, 4) picks STUMP, STAIRS or PIT


@dataclass(frozen=True)
class Terrain:
    """A course: the ground polyline and the axis-aligned obstacle boxes of hardcore mode.

    Attributes:
        x: (TERRAIN_LENGTH,) polyline vertex x, increasing by TERRAIN_STEP.
        y: (TERRAIN_LENGTH,) polyline vertex heights.
        boxes: (n, 4) obstacles as (x_min, y_min, x_max, y_max): pit walls, stumps, stair steps.
    """

    x: np.ndarray
    y: np.ndarray
    boxes: np.ndarray

    def as_dict(self) -> dict[str, np.ndarray]:
        """The arrays, as ``Terrain(**d)`` takes them back (for snapshots)."""
        return {"x": self.x.copy(), "y": self.y.copy(), "boxes": self.boxes.copy()}

    def save(self, path: str | Path) -> None:
        """Write the course to an ``.npz`` file (numpy adds the suffix if ``path`` has none),
        for ``load_terrain`` or a reset's options."""
        np.savez(path, **self.as_dict())


class Obstacle(NamedTuple):
    """One obstacle of a hardcore course: ``kind`` (one of ``OBSTACLE_KINDS``) and the x span
    of its boxes."""

    kind: str
    x_min: float
    x_max: float


OBSTACLE_KINDS = ("low stump", "high stump", "pit", "stairs up", "stairs down")


def obstacles(terrain: Terrain) -> list[Obstacle]:
    """The course's obstacles in order, told apart by their boxes as ``generate_terrain`` makes
    them: a stump is one square box (1 step a side: low; 2: high), a pit two walls 1 step wide
    and 4 deep, stairs 3 or 4 boxes 4 steps wide and 1 high, each rising or each falling by one
    step. An obstacle's boxes are consecutive in ``terrain.boxes`` and a grass stretch lies
    between two obstacles. ValueError on boxes of any other shape (a hand-made course)."""
    found: list[Obstacle] = []
    boxes = [tuple(float(v) for v in box) for box in terrain.boxes]
    i = 0
    while i < len(boxes):
        x0, y0, x1, y1 = boxes[i]
        steps_wide, steps_high = (x1 - x0) / TERRAIN_STEP, (y1 - y0) / TERRAIN_STEP
        if _near(steps_wide, 1) and _near(steps_high, 4):  # a pit's near wall, then its far one
            if i + 1 == len(boxes) or not _near(boxes[i + 1][3], y1):
                raise ValueError(f"box {i}: a pit's wall without the other")
            found.append(Obstacle("pit", x0, boxes[i + 1][2]))
            i += 2
        elif _near(steps_wide, steps_high) and (_near(steps_wide, 1) or _near(steps_wide, 2)):
            found.append(Obstacle("low stump" if _near(steps_wide, 1) else "high stump", x0, x1))
            i += 1
        elif _near(steps_wide, 4) and _near(steps_high, 1):
            j = i + 1  # the next steps start where the last one ends
            while j < len(boxes) and _near(boxes[j][0], boxes[j - 1][2], TERRAIN_STEP * 1e-6):
                j += 1
            rise = boxes[i + 1][3] - y1 if j > i + 1 else 0.0
            found.append(Obstacle("stairs up" if rise > 0 else "stairs down", x0, boxes[j - 1][2]))
            i = j
        else:
            raise ValueError(f"box {i} {boxes[i]} is none of the hardcore obstacles' boxes")
    return found


# Each kind of OBSTACLE_KINDS as generate_terrain builds it: its state and its variant (a
# stump's size in steps, the stairs' direction), and its chance in Box2D's draw.
_OBSTACLE_DRAWS = {
    "low stump": (STUMP, 1, 1 / 6),
    "high stump": (STUMP, 2, 1 / 6),
    "pit": (PIT, 0, 1 / 3),
    "stairs up": (STAIRS, 1, 1 / 6),
    "stairs down": (STAIRS, -1, 1 / 6),
}


def obstacle_chances(weights: dict[str, float]) -> np.ndarray:
    """The chance of each kind of ``OBSTACLE_KINDS``, Box2D's times ``weights``, normalized;
    ValueError for an unknown kind, a weight that is negative or not finite, or all 0."""
    unknown = set(weights) - set(OBSTACLE_KINDS)
    if unknown:
        raise ValueError(
            f"obstacle_weights: unknown kind {sorted(unknown)[0]!r}; the kinds are "
            f"{', '.join(OBSTACLE_KINDS)}"
        )
    values = []
    for kind in OBSTACLE_KINDS:
        weight = weights.get(kind, 1.0)
        if isinstance(weight, bool) or not isinstance(weight, int | float) or not weight >= 0:
            raise ValueError(f"obstacle_weights[{kind!r}] must be a number >= 0, got {weight!r}")
        if not np.isfinite(weight):
            raise ValueError(f"obstacle_weights[{kind!r}] must be finite, got {weight!r}")
        values.append(weight * _OBSTACLE_DRAWS[kind][2])
    if sum(values) == 0:
        raise ValueError("obstacle_weights: at least one kind needs a weight above 0")
    return np.asarray(values) / sum(values)


def _draw_obstacle(np_random: np.random.Generator, chances: np.ndarray) -> tuple[int, int]:
    """A weighted course's next obstacle: its state and variant, from one uniform."""
    at = int(np.searchsorted(np.cumsum(chances), np_random.random(), "right"))
    kind = OBSTACLE_KINDS[min(at, len(OBSTACLE_KINDS) - 1)]  # (the sum may round below 1)
    state, variant, _ = _OBSTACLE_DRAWS[kind]
    return state, variant


def _near(a: float, b: float, tolerance: float = 1e-6) -> bool:
    return abs(a - b) <= tolerance


def load_terrain(path: str | Path) -> Terrain:
    """A course written by ``Terrain.save``; ValueError if the file is not one."""
    try:
        arrays = np.load(path)
    except (OSError, ValueError, EOFError) as err:
        raise ValueError(f"cannot read a course from {str(path)!r}: {err}") from err
    if not isinstance(arrays, np.lib.npyio.NpzFile):
        raise ValueError(f"{str(path)!r} holds one array, not a course (Terrain.save writes .npz)")
    with arrays:
        fields = {key: arrays[key] for key in arrays.files}
    return terrain_from(fields, f"the course in {str(path)!r}")


def terrain_from(value: Terrain | dict, what: str = "terrain") -> Terrain:
    """A ``Terrain``, or the ``as_dict`` of one, checked to be a course this env can run."""
    if isinstance(value, Terrain):
        value = value.as_dict()
    if not isinstance(value, dict) or set(value) != {"x", "y", "boxes"}:
        raise ValueError(
            f"{what} must be a Terrain (env.unwrapped.terrain after a reset) or a dict with "
            f"keys x, y, boxes, got {type(value).__name__}"
        )
    try:
        x, y, boxes = (np.asarray(value[k], dtype=np.float64) for k in ("x", "y", "boxes"))
    except (TypeError, ValueError) as err:
        raise ValueError(f"{what}: x, y and boxes must be arrays of numbers ({err})") from err
    grid = np.arange(TERRAIN_LENGTH) * TERRAIN_STEP
    if x.shape != grid.shape or not np.allclose(x, grid, rtol=0, atol=1e-9):
        raise ValueError(f"{what}: x must be the {TERRAIN_LENGTH} vertices i * TERRAIN_STEP")
    if y.shape != x.shape or boxes.ndim != 2 or boxes.shape[1] != 4:
        raise ValueError(
            f"{what}: y must have shape {x.shape} and boxes (n, 4), got {y.shape} and {boxes.shape}"
        )
    if not (np.isfinite(y).all() and np.isfinite(boxes).all()):
        raise ValueError(f"{what}: y and boxes must be finite")
    if ((boxes[:, 2] <= boxes[:, 0]) | (boxes[:, 3] <= boxes[:, 1])).any():
        raise ValueError(f"{what}: every box must be (x_min, y_min, x_max, y_max) with min < max")
    return Terrain(grid, y.copy(), boxes.copy())


def draw_reset(
    np_random: np.random.Generator,
    hardcore: bool = False,
    roughness: float = 1.0,
    obstacle_rate: float = 1.0,
    obstacle_weights: dict[str, float] | None = None,
) -> tuple[Terrain, float]:
    """Box2D's reset's draws from ``np_random``, in its order: the course, then the horizontal
    push on the hull."""
    course = generate_terrain(np_random, hardcore, roughness, obstacle_rate, obstacle_weights)
    return course, float(np_random.uniform(-INITIAL_RANDOM, INITIAL_RANDOM))


def generate_terrain(
    np_random: np.random.Generator,
    hardcore: bool = False,
    roughness: float = 1.0,
    obstacle_rate: float = 1.0,
    obstacle_weights: dict[str, float] | None = None,
) -> Terrain:
    """Draw a course from ``np_random`` exactly as Box2D does, then Box2D's cloud draws.

    ``roughness`` scales the grass's random slope changes: 1.0 is Box2D's, 0.0 flat ground. The
    draws are the same whatever it is, so the obstacles and the initial push stay the same.

    ``obstacle_rate`` (hardcore courses) is the chance that a grass stretch ends in an obstacle
    (a stump, stairs or a pit): 1.0 is Box2D's course, where every one does, 0.0 a course of
    grass stretches. Below 1 each stretch's end draws one more uniform, so such a course is
    not Box2D's course of that seed with obstacles left out.

    ``obstacle_weights`` (hardcore courses) multiplies the chance of each obstacle kind of
    ``OBSTACLE_KINDS`` (a kind not named keeps 1): Box2D draws a stump, stairs or a pit, each a
    third, and then a stump's size and the stairs' direction, each a half, so 2 for
    ``"high stump"`` makes high stumps 2/7 of the obstacles rather than 1/6. None is Box2D's
    draw; with weights the kind and its variant come from one draw of their own
    (``_draw_obstacle``), so such a course is not Box2D's either.
    """
    chances = None if obstacle_weights is None else obstacle_chances(obstacle_weights)
    variant = 0  # a weighted draw's stump size or stair direction, for the next oneshot
    state = GRASS
    velocity = 0.0
    y = TERRAIN_HEIGHT
    counter = TERRAIN_STARTPAD
    oneshot = False
    xs: list[float] = []
    ys: list[float] = []
    boxes: list[tuple[float, float, float, float]] = []
    stair_steps, stair_width, stair_height = 0, 0, 0
    original_y = 0.0
    # Box2D draws one uniform per grass step. Drawn here in one call per grass stretch, up to
    # the stretch's next integers() draw, they are the same numbers (one double each, in
    # order) at a fraction of the cost of a call each.
    slopes: list[float] = []
    for i in range(TERRAIN_LENGTH):
        x = i * TERRAIN_STEP
        xs.append(x)
        if state == GRASS and not oneshot:
            toward_height = 0.01 if y < TERRAIN_HEIGHT else -0.01 if y > TERRAIN_HEIGHT else 0.0
            velocity = 0.8 * velocity + toward_height  # Box2D: 0.01 * sign(TERRAIN_HEIGHT - y)
            if i > TERRAIN_STARTPAD:
                if not slopes:
                    slopes = np_random.uniform(-1, 1, min(counter, TERRAIN_LENGTH - i)).tolist()
                velocity += roughness * slopes.pop(0) / SCALE
            y += velocity
        elif state == PIT and oneshot:
            counter = np_random.integers(3, 5)
            boxes.append((x, y - 4 * TERRAIN_STEP, x + TERRAIN_STEP, y))
            shift = TERRAIN_STEP * counter
            boxes.append((x + shift, y - 4 * TERRAIN_STEP, x + TERRAIN_STEP + shift, y))
            counter += 2
            original_y = y
        elif state == PIT and not oneshot:
            y = original_y
            if counter > 1:
                y -= 4 * TERRAIN_STEP
        elif state == STUMP and oneshot:
            counter = np_random.integers(1, 3) if chances is None else variant
            boxes.append((x, y, x + counter * TERRAIN_STEP, y + counter * TERRAIN_STEP))
        elif state == STAIRS and oneshot:
            if chances is not None:  # drawn with the kind
                stair_height = variant
            elif np_random.random() > 0.5:
                stair_height = +1
            else:
                stair_height = -1
            stair_width = np_random.integers(4, 5)
            stair_steps = np_random.integers(3, 5)
            original_y = y
            for s in range(stair_steps):
                top = y + (s * stair_height) * TERRAIN_STEP
                boxes.append(
                    (
                        x + (s * stair_width) * TERRAIN_STEP,
                        top - TERRAIN_STEP,
                        x + ((1 + s) * stair_width) * TERRAIN_STEP,
                        top,
                    )
                )
            counter = stair_steps * stair_width
        elif state == STAIRS and not oneshot:
            s = stair_steps * stair_width - counter - stair_height
            n = s / stair_width
            y = original_y + (n * stair_height) * TERRAIN_STEP
        oneshot = False
        ys.append(y)
        counter -= 1
        if counter == 0:
            counter = np_random.integers(TERRAIN_GRASS // 2, TERRAIN_GRASS)
            if (
                state == GRASS
                and hardcore
                and (obstacle_rate >= 1.0 or np_random.random() < obstacle_rate)
            ):
                if chances is None:
                    state = np_random.integers(1, _N_STATES)
                else:
                    state, variant = _draw_obstacle(np_random, chances)
                oneshot = True
            else:
                state = GRASS
                oneshot = True
    _draw_clouds(np_random)
    return Terrain(
        x=np.asarray(xs, dtype=np.float64),
        y=np.asarray(ys, dtype=np.float64),
        boxes=np.asarray(boxes, dtype=np.float64).reshape(-1, 4),
    )


def _draw_clouds(np_random: np.random.Generator) -> None:
    """Consume the draws of Box2D's ``_generate_clouds`` so the initial push matches Box2D's."""
    # Box2D: per cloud, uniform(0, TERRAIN_LENGTH) then 5 x 2 uniform(0, 5 * TERRAIN_STEP);
    # each uniform takes one double from the stream, as random() does.
    np_random.random(TERRAIN_LENGTH // 20 * (1 + 5 * 2))
