"""The v2 candidate's landing (bipedal_mj.landing, ``toi_landing=True``): knees that open and
close, a callback that leaves every other model alone."""

from __future__ import annotations

import ctypes
import pickle

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import bipedal_mj  # noqa: F401  (registers the ids)
from bipedal_mj import landing
from bipedal_mj.heuristic import HeuristicWalker
from bipedal_mj.registration import DEFAULT_HARDCORE_ID, DEFAULT_ID, V2_KWARGS

V2 = "v2"  # the candidate: the latest id with V2_KWARGS
V2_HARDCORE = "v2-hardcore"


def make(name: str) -> gym.Env:
    if name == V2:
        return gym.make(DEFAULT_ID, **V2_KWARGS)
    if name == V2_HARDCORE:
        return gym.make(DEFAULT_HARDCORE_ID, **V2_KWARGS)
    return gym.make(name)


def heuristic_walk(env_id: str, seed: int, steps: int) -> tuple[list, list, list]:
    env = make(env_id)
    obs, _ = env.reset(seed=seed)
    walker, observations, gaps, flags = HeuristicWalker(), [obs], [], [obs[[8, 13]]]
    for _ in range(steps):
        obs, _, terminated, truncated, _ = env.step(walker(obs))
        observations.append(obs)
        flags.append(obs[[8, 13]])
        if env_id == V2:
            gaps.append(env.unwrapped.physics.knee_gaps()[0])
        if terminated or truncated:
            break
    env.close()
    return observations, gaps, flags


def test_a_landing_knee_opens_and_closes():
    """Box2D's knee anchors part by 2.1 cm on average at a landing and 0.14 cm elsewhere."""
    _, gaps, flags = heuristic_walk(V2, seed=0, steps=300)
    gaps, flags = np.array(gaps), np.array(flags)
    landings = (flags[:-1] == 0) & (flags[1:] == 1)  # off the ground, then on it
    at_landings = gaps[landings]
    elsewhere = gaps[~landings]
    assert landings.sum() >= 5
    assert at_landings.mean() > 5 * np.median(elsewhere), "landing knees should come apart"
    assert np.median(elsewhere) < 3e-3, "a knee away from a landing should stay (nearly) closed"
    # The knee's equality pulls an opened knee together within a few steps.
    shrink = [
        gaps[t + 1 : t + 6, leg].min() / gaps[t, leg]
        for t, leg in zip(*np.nonzero(landings), strict=True)
        if gaps[t, leg] > 5e-3 and t + 6 <= len(gaps)
    ]
    assert len(shrink) >= 3 and np.median(shrink) < 0.6


def test_v1_steps_as_before_beside_the_v2_candidate():
    alone, _, _ = heuristic_walk(DEFAULT_ID, seed=3, steps=150)
    heuristic_walk(V2, seed=3, steps=50)
    again, _, _ = heuristic_walk(DEFAULT_ID, seed=3, steps=150)
    np.testing.assert_array_equal(np.array(alone), np.array(again))


def test_v2_envs_interleaved_step_as_alone():
    alone, _, _ = heuristic_walk(V2, seed=5, steps=120)
    envs = [make(i) for i in (V2, DEFAULT_ID, V2_HARDCORE)]
    observations = [env.reset(seed=5)[0] for env in envs]
    walkers = [HeuristicWalker() for _ in envs]
    first = [observations[0]]
    for _ in range(len(alone) - 1):
        for k, env in enumerate(envs):
            observations[k] = env.step(walkers[k](observations[k]))[0]
        first.append(observations[0])
    np.testing.assert_array_equal(np.array(alone), np.array(first))


def walker2d_run(steps: int = 200) -> np.ndarray:
    env = gym.make("Walker2d-v5")
    env.reset(seed=1)
    rng = np.random.default_rng(0)
    states = []
    for _ in range(steps):
        obs, *_ = env.step(rng.uniform(-1, 1, 6))
        states.append(obs)
    env.close()
    return np.array(states)


def test_the_callback_leaves_other_models_alone():
    pytest.importorskip("gymnasium.envs.mujoco.walker2d_v5")
    before = walker2d_run()
    heuristic_walk(V2, seed=0, steps=30)  # compiles and installs the callback
    np.testing.assert_array_equal(before, walker2d_run())
    with landing.installed():  # even while it is MuJoCo's mjcb_passive
        np.testing.assert_array_equal(before, walker2d_run())


def test_a_users_passive_callback_is_put_back():
    calls = []
    user = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_void_p)(lambda m, d: calls.append(1))
    mujoco.set_mjcb_passive(user)
    try:
        heuristic_walk(V2, seed=0, steps=5)
        model = mujoco.MjModel.from_xml_string("<mujoco/>")
        mujoco.mj_step(model, mujoco.MjData(model))
        assert calls, "the user's callback should be installed again after the env's step"
    finally:
        mujoco.set_mjcb_passive(None)


def test_v2_snapshot_and_pickle_continue_exactly():
    """Mid-walk (knees opening and closing), a snapshot and a pickled copy go on exactly."""
    env = make(V2).unwrapped
    obs, _ = env.reset(seed=2)
    walker = HeuristicWalker()
    for _ in range(60):
        obs = env.step(walker(obs))[0]
    copy, state, saved = pickle.loads(pickle.dumps(env)), env.physics.get_state(), (obs, walker)
    saved = pickle.loads(pickle.dumps(saved))

    def walk(env: gym.Env, obs: np.ndarray, walker: HeuristicWalker) -> np.ndarray:
        seen = []
        for _ in range(40):
            obs = env.step(walker(obs))[0]
            seen.append(obs)
        return np.array(seen)

    ahead = walk(env, *pickle.loads(pickle.dumps(saved)))
    env.physics.set_state(state)
    np.testing.assert_array_equal(ahead, walk(env, *pickle.loads(pickle.dumps(saved))))
    np.testing.assert_array_equal(ahead, walk(copy, *saved))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"toi_landing": "yes"}, "toi_landing must be True or False"),
        ({"toi_landing": True, "start": "spawn"}, "start must be one of"),
        ({"start": "reset"}, 'start="reset" needs toi_landing=True'),
    ],
)
def test_bad_landing_keywords_raise(kwargs, message):
    with pytest.raises(ValueError, match=message):
        gym.make(DEFAULT_ID, **kwargs)


def test_reset_start_gives_box2ds_reset_observation():
    pytest.importorskip("Box2D")
    for seed in (1000, 1001):
        box2d = gym.make("BipedalWalker-v3").reset(seed=seed)[0]
        ours = gym.make(DEFAULT_ID, toi_landing=True, start="reset").reset(seed=seed)[0]
        np.testing.assert_allclose(ours[:14], box2d[:14], atol=1e-4)


def test_box2ds_reset_returns_with_the_hips_shut_and_the_knees_apart():
    # Why v2's start opens the knees alone: Box2D spawns the hips 0.53 apart, but its reset's
    # own first step (60 position iterations) has shut them by the time reset() returns.
    pytest.importorskip("Box2D")
    env = gym.make("BipedalWalker-v3").unwrapped
    env.reset(seed=1000)
    gaps = [np.linalg.norm(np.subtract(j.anchorA, j.anchorB)) for j in env.joints]
    hips, knees = gaps[0::2], gaps[1::2]
    assert max(hips) < 0.002 and min(knees) > 0.15
