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

    from bipedal_mj.constants import SCALE, TERRAIN_END_X
    from bipedal_mj.reward import REWARD_TERMS, RewardWeights, weight_array
    from bipedal_mj.task import _outcomes

    env = gym.make("PlanarBiped-v0").unwrapped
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
    flags = np.zeros((n, 2), bool)
    # Every walker on walker 0's course.
    ground_y, boxes, edges, n_boxes = physics.lidar_course
    course = (np.tile(ground_y[:1], (n, 1)), np.tile(boxes[:1], (n, 1, 1)),
              np.tile(edges[:1], (n, 1, 1, 1)), np.repeat(n_boxes[:1], n))  # fmt: skip
    _outcomes(qpos, qvel, physics.hull_origin, physics.hull_com, flags, *course,
              weight_array(RewardWeights()), actions, hull_contact, prev_x, prev_angle,
              readings, lidar, obs, terms, reward, fallen, terminated)  # fmt: skip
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
