"""The native vector env against Gymnasium's SyncVectorEnv over single PlanarBiped envs."""

import copy

import gymnasium as gym
import numpy as np
import pytest

from bipedal_mj.domain import STUDY_RANGES
from bipedal_mj.vector import PlanarBipedVectorEnv

SAME_STEP = {"autoreset_mode": gym.vector.AutoresetMode.SAME_STEP}


def native(n, **kwargs):
    return gym.make_vec("PlanarBiped-v1", num_envs=n, **kwargs)


def synced(n, **kwargs):
    return gym.make_vec(
        "PlanarBiped-v1", num_envs=n, vectorization_mode="sync", vector_kwargs=SAME_STEP, **kwargs
    )


def test_make_vec_gives_the_native_env_in_same_step_mode():
    envs = native(3)
    assert isinstance(envs.unwrapped, PlanarBipedVectorEnv)
    assert envs.metadata["autoreset_mode"] == gym.vector.AutoresetMode.SAME_STEP
    assert envs.observation_space.shape == (3, 24) and envs.action_space.shape == (3, 4)


def assert_same_info(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for key in a:
        if key == "final_obs":
            for x, y in zip(a[key], b[key], strict=True):
                assert (x is None and y is None) or np.array_equal(x, y)
        elif key == "final_info":
            assert_same_info(a[key], b[key])
        else:
            assert np.array_equal(a[key], b[key]), key


RANDOMIZED = STUDY_RANGES  # every knob of bipedal_mj.domain on


@pytest.mark.parametrize(
    "landing",
    [{}, {"toi_landing": True}, {"toi_landing": True, "start": "reset"}, RANDOMIZED,
     {"toi_landing": True} | RANDOMIZED],
    ids=["v1", "v2", "v2-reset-start", "v1-randomized", "v2-randomized"],
)  # fmt: skip
def test_steps_exactly_as_n_single_envs_through_resets_and_truncations(landing):
    n, limit = 6, 60  # a short time limit so that truncations happen too
    ours = native(n, max_episode_steps=limit, **landing)
    theirs = synced(n, max_episode_steps=limit, **landing)
    obs_a, info_a = ours.reset(seed=11)
    obs_b, info_b = theirs.reset(seed=11)
    assert np.array_equal(obs_a, obs_b)
    assert_same_info(info_a, info_b)
    rng = np.random.default_rng(0)
    ended = truncated_seen = 0
    for _ in range(150):
        actions = rng.uniform(-1, 1, (n, 4)).astype(np.float32)
        a, b = ours.step(actions), theirs.step(actions)
        for x, y in zip(a[:4], b[:4], strict=True):
            assert np.array_equal(x, y)
        assert_same_info(a[4], b[4])
        ended += int((a[2] | a[3]).sum())
        truncated_seen += int(a[3].sum())
    assert ended > n and truncated_seen > 0
    # A reset without a seed goes on with each env's generator, as each single env's does.
    obs_a, _ = ours.reset()
    obs_b, _ = theirs.reset()
    assert np.array_equal(obs_a, obs_b)


def test_each_copy_has_its_own_course_and_seed():
    envs = native(4)
    obs, _ = envs.reset(seed=0)
    terrains = envs.unwrapped.physics.terrains
    assert len({t.y.tobytes() for t in terrains}) == 4
    assert len({row.tobytes() for row in obs}) == 4


def test_snapshot_continues_bit_for_bit():
    envs = native(3).unwrapped
    envs.reset(seed=5)
    rng = np.random.default_rng(1)
    for _ in range(40):
        envs.step(rng.uniform(-1, 1, (3, 4)))
    snapshot = copy.deepcopy(envs.get_state())
    actions = rng.uniform(-1, 1, (80, 3, 4))
    first = [envs.step(a)[:4] for a in actions]
    other = native(3).unwrapped
    other.reset(seed=99)  # a different history, overwritten by the snapshot
    other.set_state(snapshot)
    second = [other.step(a)[:4] for a in actions]
    for x, y in zip(first, second, strict=True):
        for u, v in zip(x, y, strict=True):
            assert np.array_equal(u, v)


def test_episode_seeds_make_episodes_independent_of_history():
    def seed_of(slot: int, episode: int) -> int:
        return 1000 * episode + slot

    a, b = native(2).unwrapped, native(2).unwrapped
    for envs in (a, b):
        envs.seed_every_episode(seed_of)
    obs_a, _ = a.reset(seed=0)
    obs_b, _ = b.reset(seed=123)  # the base seed no longer matters
    assert np.array_equal(obs_a, obs_b)
    single = gym.make("PlanarBiped-v1")
    expected, _ = single.reset(seed=seed_of(1, 0))
    assert np.array_equal(obs_a[1], expected)


def test_restart_from_a_snapshot_numbers_the_new_episodes_on():
    def seed_of(slot: int, episode: int) -> int:
        return 1000 * episode + slot

    envs = native(2).unwrapped
    envs.seed_every_episode(seed_of)
    envs.reset(seed=0)
    snapshot = envs.get_state()
    snapshot["episodes"] = np.array([3, 5])  # as if it had run a while
    obs = envs.restart_from(snapshot)
    assert list(envs.get_state()["episodes"]) == [4, 6]
    expected, _ = gym.make("PlanarBiped-v1").reset(seed=seed_of(1, 5))
    assert np.array_equal(obs[1], expected)


@pytest.mark.parametrize(
    "bad, message",
    [(np.full((2, 4), np.nan), "finite"), (np.zeros((3, 4)), "shape"), (np.zeros(4), "shape")],
)
def test_bad_actions_raise(bad, message):
    envs = native(2)
    envs.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        envs.step(bad)


def test_stepping_before_reset_is_an_error():
    with pytest.raises(gym.error.ResetNeeded):
        native(2).step(np.zeros((2, 4)))


def test_a_snapshot_from_before_the_motors_were_per_walker_still_restores():
    envs = native(2).unwrapped
    envs.reset(seed=3)
    snapshot = envs.get_state()
    del snapshot["task"]["physics"]["motors"]  # as checkpoints written before 2026-12-20 hold
    for _ in range(5):
        envs.step(np.zeros((2, 4)))
    envs.set_state(snapshot)
    fresh = native(2).unwrapped
    fresh.reset(seed=3)
    actions = np.random.default_rng(0).uniform(-1, 1, (20, 2, 4))
    for a in actions:
        assert np.array_equal(envs.step(a)[0], fresh.step(a)[0])
