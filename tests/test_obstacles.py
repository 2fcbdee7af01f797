"""A hardcore course's obstacles told apart (bipedal_mj.terrain.obstacles) and an evaluation's
falls put to them (agents.obstacles)."""

import numpy as np
import pytest

from agents.evaluate import evaluate
from agents.obstacles import GRASS, REACH, obstacle_table, stop_place
from bipedal_mj.constants import TERRAIN_STEP
from bipedal_mj.terrain import OBSTACLE_KINDS, Obstacle, Terrain, generate_terrain, obstacles

DRAWN_KIND = {1: "stump", 2: "stairs", 3: "pit"}  # generate_terrain's states


class Recording:
    """A generator that notes the obstacle states a course draws (integers(1, 4))."""

    def __init__(self, seed: int) -> None:
        self.rng, self.kinds = np.random.default_rng(seed), []

    def integers(self, low, high=None, *args):
        value = self.rng.integers(low, high, *args)
        if (low, high) == (1, 4):
            self.kinds.append(DRAWN_KIND[int(value)])
        return value

    def uniform(self, *args):
        return self.rng.uniform(*args)

    def random(self, *args):
        return self.rng.random(*args)


@pytest.mark.parametrize("seed", range(20))
def test_the_obstacles_are_the_ones_the_course_drew(seed):
    drawn = Recording(seed)
    course = generate_terrain(drawn, hardcore=True)
    found = obstacles(course)
    kinds = [o.kind.split()[-1] if "stump" in o.kind else o.kind.split()[0] for o in found]
    # The last one drawn may fall past the course's end, where no box of it is built.
    assert kinds == drawn.kinds[: len(kinds)] and len(drawn.kinds) - len(kinds) in (0, 1)
    boxes = {kind: [] for kind in OBSTACLE_KINDS}
    for box in course.boxes:
        for o in found:
            if o.x_min <= box[0] and box[2] <= o.x_max:
                boxes[o.kind].append(box)
    assert sum(map(len, boxes.values())) == len(course.boxes)  # every box in one obstacle
    for kind, sign in (("stairs up", 1), ("stairs down", -1)):
        for start, end in zip(boxes[kind], boxes[kind][1:], strict=False):
            if np.isclose(end[0], start[2]):  # steps of one flight
                assert np.sign(end[3] - start[3]) == sign
    gaps = [b.x_min - a.x_max for a, b in zip(found, found[1:], strict=False)]
    assert min(gaps) >= 4 * TERRAIN_STEP  # grass between two obstacles


def test_a_course_without_obstacles_has_none_and_odd_boxes_are_refused():
    assert obstacles(generate_terrain(np.random.default_rng(0), hardcore=False)) == []
    course = generate_terrain(np.random.default_rng(0), hardcore=True)
    odd = Terrain(course.x, course.y, np.array([[1.0, 0.0, 2.5, 0.3]]))
    with pytest.raises(ValueError, match="none of the hardcore obstacles"):
        obstacles(odd)


def test_a_stop_belongs_to_the_nearest_obstacle_within_reach():
    course = [Obstacle("low stump", 10.0, 10.5), Obstacle("pit", 13.0, 15.0)]
    assert stop_place(course, 10.2) == "low stump"
    assert stop_place(course, 10.0 - REACH + 0.01) == "low stump"  # the feet met it first
    assert stop_place(course, 10.0 - REACH - 0.01) == GRASS
    assert stop_place(course, 12.0) == "pit"  # 1.5 past the stump, 1.0 before the pit
    assert stop_place(course, 15.0 + REACH + 0.01) == GRASS
    assert stop_place([], 5.0) == GRASS


def test_the_table_counts_reaches_falls_and_time_outs_per_kind():
    stopped_at, fallen = ["", "pit", GRASS, "pit"], [False, True, True, False]
    reached = [["high stump", "pit"], ["high stump", "pit", "pit"], [], ["pit"]]
    table = obstacle_table(stopped_at, fallen, reached)
    quarter = pytest.approx(1 / 4)
    assert table["pit"] == {
        "fell": 1, "stuck": 1, "reached": 4, "fall_rate": quarter, "stuck_rate": quarter
    }  # fmt: skip
    assert table["high stump"] == {
        "fell": 0, "stuck": 0, "reached": 2, "fall_rate": 0, "stuck_rate": 0
    }  # fmt: skip
    assert table["stairs up"]["reached"] == 0 and table[GRASS] == {"fell": 1, "stuck": 0}


def test_an_evaluation_on_hardcore_courses_puts_each_stop_somewhere():
    # Episodes end on several steps, through autoresets: each keeps its own course.
    result = evaluate("ppo-hardcore", 12, num_envs=4, env_id="PlanarBipedHardcore-v1")
    assert len(result.stopped_at) == len(result.reached) == 12
    ends = zip(result.fallen, result.lengths, strict=True)
    timed_out = [not fell and n == 2000 for fell, n in ends]
    for fell, out, place, reached in zip(
        result.fallen, timed_out, result.stopped_at, result.reached, strict=True
    ):
        assert (place != "") == (fell or out)  # a fall or the time limit
        assert place in (GRASS, "") or place in reached
    table = result.summary()["obstacles"]
    assert sum(row["fell"] for row in table.values()) == sum(result.fallen)
    assert sum(row["stuck"] for row in table.values()) == sum(timed_out)
    assert sum(len(r) for r in result.reached) > 12  # they walked past obstacles
    plain = evaluate("ppo", 2, num_envs=2)  # no obstacles: nothing to say
    assert plain.stopped_at == [] and "obstacles" not in plain.summary()
