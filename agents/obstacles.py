"""Where walkers fall on hardcore courses: each fall put to the obstacle it happened at.

An evaluation on the native env (``agents.evaluate.run_episodes``) knows each episode's course
(its obstacles: ``bipedal_mj.terrain.obstacles``) and where the hull was when it ended
(``info["x_position"]``). A fall belongs to the obstacle whose boxes' span is nearest the hull's
x, if within ``REACH`` of it, else to the grass; an obstacle counts as reached once the hull came
within ``REACH`` of its start. A kind's falls over its reaches is then how often that obstacle
stops the walker: what a curriculum or a learner has to work on.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from bipedal_mj.terrain import OBSTACLE_KINDS, Obstacle, Terrain, obstacles

# About the walker's length (its hull is 2.1 wide, a leg 1.1 long): its feet meet a stump while
# the hull is still that far before it, and it tips over that far past a pit's far wall.
REACH = 1.5
GRASS = "grass"


class CourseTally:
    """The obstacles of the course each env row runs, and for each finished episode where it
    fell and which obstacles it reached."""

    def __init__(self, courses: list[Terrain], episodes: int) -> None:
        self._rows = [obstacles(course) for course in courses]
        self.fell_at = [""] * episodes
        self.reached: list[list[str]] = [[] for _ in range(episodes)]

    def started(self, rows: np.ndarray, courses: list[Terrain]) -> None:
        """``rows`` began new episodes on ``courses`` (the env's, indexed by row)."""
        for row in rows:
            self._rows[row] = obstacles(courses[row])

    def finished(self, episode: int, row: int, x: float, fallen: bool) -> None:
        """Episode ``episode`` ended on ``row`` with the hull at ``x``."""
        course = self._rows[row]
        self.reached[episode] = [o.kind for o in course if o.x_min - REACH <= x]
        if fallen:
            self.fell_at[episode] = fall_place(course, x)


def fall_place(course: list[Obstacle], x: float) -> str:
    """The kind of the obstacle a fall with the hull at ``x`` happened at, or ``GRASS``."""
    distance, kind = min(
        ((max(o.x_min - x, x - o.x_max, 0.0), o.kind) for o in course), default=(math.inf, GRASS)
    )
    return kind if distance <= REACH else GRASS


def final_x(info: dict[str, Any], row: int) -> float:
    """The hull's x at the end of the episode that ended on ``row`` this step (SAME_STEP
    autoreset puts the new episode's in ``info`` and the finished one's in ``final_info``)."""
    final = info.get("final_info", {})
    source = final if "x_position" in final else info
    return float(np.asarray(source["x_position"])[row])


def obstacle_table(fell_at: list[str], reached: list[list[str]]) -> dict[str, dict[str, Any]]:
    """Per obstacle kind: times reached, falls at it and their share; and the falls on grass."""
    table: dict[str, dict[str, Any]] = {}
    for kind in OBSTACLE_KINDS:
        times = sum(kinds.count(kind) for kinds in reached)
        falls = fell_at.count(kind)
        rate = falls / times if times else 0.0
        table[kind] = {"reached": times, "fell": falls, "fall_rate": rate}
    table[GRASS] = {"fell": fell_at.count(GRASS)}
    return table


def format_obstacles(table: dict[str, dict[str, Any]]) -> str:
    """``stump 12 of 300 (4 %), ...; grass 3``: falls of reaches, per kind."""
    parts = [
        f"{kind} {row['fell']} of {row['reached']} ({100 * row['fall_rate']:.0f} %)"
        for kind, row in table.items()
        if kind != GRASS
    ]
    return f"{', '.join(parts)}; on grass {table[GRASS]['fell']}"
