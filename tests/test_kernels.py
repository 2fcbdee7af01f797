"""The compiled kernels against plain numpy statements of the same rules."""

import numpy as np
import pytest

from bipedal_mj.contacts import LegContacts


def listener_reference(state, sensors, first, n_tiles, box2d, placed):
    """Box2D's contact listener over one control step, as array statements (the numpy code
    the kernel replaced)."""
    flags, touching_before, pieces_before, spawn = state
    n, substeps, width = sensors.shape

    def touching_of(rows):
        return (rows[:, first : first + 2 * n_tiles] > 0).reshape(len(rows), 2, n_tiles)

    touching = touching_of(sensors[:, 0])
    if not box2d:
        return touching.any(axis=-1), touching, placed.copy(), np.zeros_like(spawn)
    same = (placed == pieces_before)[:, None, :]
    began = (touching & ~(touching_before & same)).any(axis=-1)
    ended = (touching_before & ~(touching & same)).any(axis=-1) | spawn[:, None]
    flags = np.where(ended, False, np.where(began, True, flags))
    later = touching_of(sensors[:, 1:].reshape(n * (substeps - 1), width))
    landed = later.reshape(n, substeps - 1, 2, n_tiles).any(axis=1) & ~touching
    return flags | landed.any(axis=-1), touching | landed, placed.copy(), np.zeros_like(spawn)


@pytest.mark.parametrize("box2d", [True, False], ids=["box2d", "touching"])
def test_contact_listener_kernel_equals_the_array_rules(box2d):
    rng = np.random.default_rng(0)
    n, n_tiles, substeps, first = 5, 6, 5, 3
    width = first + 2 * n_tiles + 2
    legs = LegContacts(n, n_tiles, slice(first, first + 2 * n_tiles), box2d)
    start = rng.random((n, width)) < 0.2
    pieces = rng.integers(0, 4, (n, n_tiles))
    legs.reset(np.arange(n), start.astype(float), pieces)
    state = legs.get_state()
    seen = set()
    for _ in range(300):
        # Sparse contacts that mostly persist, and tiles that now and then change piece.
        sensors = (rng.random((n, substeps, width)) < 0.03).astype(float)
        pieces = np.where(rng.random((n, n_tiles)) < 0.1, rng.integers(0, 4, (n, n_tiles)), pieces)
        want = listener_reference(state, sensors, first, n_tiles, box2d, pieces)
        legs.update(sensors, pieces)
        state = legs.get_state()
        for got, expected in zip(state, want, strict=True):
            np.testing.assert_array_equal(got, expected)
        seen.update(state[0].ravel().tolist())
    assert seen == {False, True}  # both flag values were exercised


def test_step_outcomes_kernel_equals_box2ds_reward_and_episode_end():
    """The fused step kernel's reward and termination against BipedalWalker-v3's statements:
    shaping = 130 x / SCALE - 5 |angle|, reward = shaping change - 0.00035 * 80 * sum |a|, and a
    fall (hull contact or x < 0) gives -100 instead and ends the episode, as does the course end."""
    import gymnasium as gym

    from bipedal_mj import kernels
    from bipedal_mj.constants import SCALE, TERRAIN_END_X
    from bipedal_mj.reward import REWARD_TERMS, RewardWeights, weight_array
    from bipedal_mj.task import STEP_RULES

    env = gym.make("PlanarBiped-v1").unwrapped
    env.reset(seed=0)
    physics = env.physics
    rng = np.random.default_rng(1)
    n = 64
    qpos = np.tile(physics.qpos, (n, 1)) + rng.normal(0.0, 0.3, (n, 7))
    qpos[:8, 0] = rng.uniform(-20.0, -5.0, 8)  # walked off the start: x < 0
    qpos[8:12, 0] = TERRAIN_END_X + 1.0  # past the course's end
    qvel = rng.normal(0.0, 1.0, (n, 7))
    hull_contact = rng.random(n) < 0.2
    actions = rng.uniform(-1.0, 1.0, (n, 4))
    prev_x, prev_angle = rng.uniform(0.0, 5.0, n), rng.normal(0.0, 0.2, n)
    expect_prev = prev_x.copy(), prev_angle.copy()
    readings, lidar = np.empty((n, 14)), np.empty((n, 10))
    obs, terms, reward = np.empty((n, 24), np.float32), np.empty((n, 4)), np.empty(n)
    fallen, terminated = np.empty(n, bool), np.empty(n, bool)
    flags = rng.random((n, 2)) < 0.5
    # Every walker on walker 0's course.
    ground_y, boxes, edges, n_boxes = physics.lidar_course
    columns = np.arange(7)
    walkers = kernels.Walkers(
        qpos, qvel, columns, columns, physics.hull_origin, physics.hull_com, flags,
        ground_y=np.tile(ground_y[:1], (n, 1)), boxes=np.tile(boxes[:1], (n, 1, 1)),
        edges=np.tile(edges[:1], (n, 1, 1, 1)), n_boxes=np.repeat(n_boxes[:1], n),
    )  # fmt: skip
    scoring = kernels.Scoring(weight_array(RewardWeights()), prev_x, prev_angle)
    out = kernels.Outcomes(readings, lidar, obs, terms, reward, fallen, terminated)
    kernels.outcomes(kernels.plain(walkers), STEP_RULES, kernels.plain(scoring), actions,
                     hull_contact, kernels.plain(out))  # fmt: skip
    x, angle = qpos[:, 0] + physics.hull_origin[0], qpos[:, 2]
    shaping = 130 * x / SCALE - 5.0 * np.abs(angle)
    before = 130 * expect_prev[0] / SCALE - 5.0 * np.abs(expect_prev[1])
    want_fall = hull_contact | (x < 0)
    want = np.where(want_fall, -100.0, shaping - before - 0.00035 * 80 * np.abs(actions).sum(1))
    np.testing.assert_allclose(reward, want, rtol=0, atol=1e-9)
    np.testing.assert_allclose(terms.sum(axis=1), reward, rtol=0, atol=1e-12)
    assert len(REWARD_TERMS) == terms.shape[1]
    np.testing.assert_array_equal(fallen, want_fall)
    np.testing.assert_array_equal(terminated, want_fall | (x > TERRAIN_END_X))
    assert want_fall[:8].all() and terminated[8:12].all()
    np.testing.assert_array_equal(prev_x, x)  # the next step's shaping starts here
    np.testing.assert_array_equal(prev_angle, angle)
    np.testing.assert_array_equal(obs[:, 14:], lidar.astype(np.float32))
    # The observation's first 14 values, bit for bit, as BipedalWalker-v3 scales them (the
    # centre of mass's velocity from the origin's: v + omega x r).
    from bipedal_mj.constants import FPS, VIEWPORT_H, VIEWPORT_W

    omega, (cx, cz) = qvel[:, 2], physics.hull_com
    rx, ry = np.cos(angle) * cx - np.sin(angle) * cz, np.sin(angle) * cx + np.cos(angle) * cz
    vx, vy = qvel[:, 0] - omega * ry, qvel[:, 1] + omega * rx
    speeds = qvel[:, 3:7] * [1 / 4, 1 / 6, 1 / 4, 1 / 6]
    head = [angle, 2.0 / FPS * omega, 0.3 * (VIEWPORT_W / SCALE) / FPS * vx,
            0.3 * (VIEWPORT_H / SCALE) / FPS * vy, qpos[:, 3], speeds[:, 0], qpos[:, 4] + 1.0,
            speeds[:, 1], flags[:, 0], qpos[:, 5], speeds[:, 2], qpos[:, 6] + 1.0, speeds[:, 3],
            flags[:, 1]]  # fmt: skip
    np.testing.assert_array_equal(obs[:, :14], np.stack(head, axis=1).astype(np.float32))


def test_motor_window_and_event_kernels_equal_the_numpy_statements():
    from bipedal_mj.constants import MOTORS_TORQUE, TERRAIN_STEP
    from bipedal_mj.kernels import events, windows_that_moved
    from bipedal_mj.physics import _WINDOW, MOTOR_SPEEDS, drive_motors

    def _windows_that_moved(qpos, rows, origin_x, cells, moved, ends):
        return windows_that_moved(qpos, rows, origin_x, _WINDOW, TERRAIN_STEP, cells, moved, ends)

    rng = np.random.default_rng(2)
    actions = rng.uniform(-1.0, 1.0, (6, 4))
    actions[0] = [0.0, -0.0, 1.0, -1.0]
    speeds, torques = np.empty((6, 4)), np.empty((6, 4))
    drive_motors(actions, speeds, torques)
    np.testing.assert_array_equal(speeds, MOTOR_SPEEDS * np.sign(actions))
    assert not np.signbit(speeds[0, :2]).any()  # a zero action spins nothing, of either sign
    np.testing.assert_array_equal(torques, MOTORS_TORQUE * np.abs(actions))
    # The tile window moves when either end crosses a terrain step, exactly at the boundaries.
    n = 8
    qpos = np.zeros((n, 7))
    qpos[:, 0] = rng.uniform(0.0, 80.0, n)
    qpos[1, 0] = 10 * TERRAIN_STEP - _WINDOW[1]  # the window's far end on a step boundary
    qpos[2, 0] = np.nan  # a blown-up walker keeps its window
    origin_x = 4.666667
    cells = np.full((n, 2), -1, dtype=np.int64)
    cells[3] = ((qpos[3, 0] + origin_x + _WINDOW) // TERRAIN_STEP).astype(np.int64)  # unmoved
    before = cells.copy()
    rows, moved, ends = np.arange(n), np.empty(n, dtype=np.int64), np.empty((n, 2))
    count = _windows_that_moved(qpos, rows, origin_x, cells, moved, ends)
    want = ((qpos[:, :1] + origin_x + _WINDOW) // TERRAIN_STEP)[[0, 1, 4, 5, 6, 7]]
    assert moved[:count].tolist() == [0, 1, 4, 5, 6, 7]
    np.testing.assert_array_equal(cells[[0, 1, 4, 5, 6, 7]], want.astype(np.int64))
    np.testing.assert_array_equal(ends[:count], (qpos[:, :1] + origin_x + _WINDOW)[moved[:count]])
    np.testing.assert_array_equal(cells[[2, 3]], before[[2, 3]])
    assert _windows_that_moved(qpos, rows, origin_x, cells, moved, ends) == 0  # none moved since
    # The hull's contact at any substep; a clock short of the step's end means it stopped.
    sensors = np.zeros((3, 5, 4))
    sensors[1, 3, 2] = 1.0  # walker 1's hull (sensor 2) touched at substep 3
    sensors[2, 0, 1] = 1.0  # another sensor of walker 2
    times = np.array([0.02, 0.02, 0.012])  # the clocks after the step
    hull, diverged = np.empty(3, bool), np.empty(3, bool)
    assert events(sensors, 2, times, np.full(3, 0.018), hull, diverged) == 1
    assert hull.tolist() == [False, True, False] and diverged.tolist() == [False, False, True]


def test_the_compiled_step_is_one_module_that_reads_nothing_of_the_others():
    """numba's disk cache checks only the cached function's own source file, and freezes the
    globals a kernel reads: so every cached compiled function is in kernels.py, which imports
    nothing of the project (its numbers come in as arguments). landing.py's callback reads
    MuJoCo's struct layout, frozen when it compiles, so it compiles anew in each process and
    caches nothing."""
    import ast
    from pathlib import Path

    package = Path(__file__).resolve().parents[1] / "bipedal_mj"
    for path in package.glob("*.py"):
        imported = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                imported |= {alias.name.split(".")[0] for alias in node.names}
            elif isinstance(node, ast.ImportFrom):
                imported.add((node.module or "").split(".")[0])
        if path.name == "kernels.py":
            assert imported == {"__future__", "typing", "numba", "numpy"}, imported
        elif path.name == "landing.py":
            assert "cache=True" not in path.read_text(), "landing's callback must not be cached"
        else:
            assert "numba" not in imported, f"{path.name} compiles code outside kernels.py"


def test_an_edit_of_a_constant_reaches_the_cached_step(tmp_path):
    """An edit of Box2D's constants (here the viewport width, which scales the observed x
    velocity) changes what the cached kernels compute, with their cache in use."""
    import os
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    shutil.copytree(root / "bipedal_mj", tmp_path / "bipedal_mj",
                    ignore=shutil.ignore_patterns("__pycache__"))  # fmt: skip
    shutil.copytree(root / "envs", tmp_path / "envs")
    walk = """
import gymnasium as gym
import numpy as np
import bipedal_mj
from bipedal_mj import kernels
env = gym.make("PlanarBiped-v1")
obs, _ = env.reset(seed=0)
step = env.step(np.full(4, 0.5, dtype=np.float32))[0]
print(obs[2], step[2], sum(kernels.outcomes.stats.cache_hits.values()))
"""
    env = {**os.environ, "PYTHONPATH": str(tmp_path)}

    def run() -> tuple[float, float, int]:
        command = [sys.executable, "-c", walk]
        done = subprocess.run(command, cwd=tmp_path, env=env, check=True, capture_output=True)
        at_reset, after_step, hits = done.stdout.split()
        return float(at_reset), float(after_step), int(hits)

    first = run()  # compiled and cached
    assert first[0] != 0 and first[1] != 0
    constants = tmp_path / "bipedal_mj" / "constants.py"
    text = constants.read_text()
    assert "VIEWPORT_W = 600\n" in text
    constants.write_text(text.replace("VIEWPORT_W = 600\n", "VIEWPORT_W = 1200\n", 1))
    at_reset, after_step, hits = run()
    assert hits > 0  # the kernel came from the cache ...
    assert at_reset == pytest.approx(2 * first[0], rel=1e-6)  # ... and scales by the new width
    assert after_step == pytest.approx(2 * first[1], rel=1e-6)
