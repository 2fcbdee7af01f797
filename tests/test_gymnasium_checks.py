"""Gymnasium's generic checks on every registered PlanarBiped id: the API checker, the passive
checker, determinism of two seeded instances, and pickling as Gymnasium's own env tests do it
(``tests/envs/test_envs.py::test_pickle_env``), with the copy asserted to go on exactly where the
original stands; and deep copies and pickles of the native vector env."""

from __future__ import annotations

import copy
import pickle
import warnings
from collections.abc import Callable

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env, data_equivalence
from gymnasium.utils.passive_env_checker import env_render_passive_checker
from gymnasium.wrappers.common import PassiveEnvChecker

ENV_IDS = sorted(env_id for env_id in gym.registry if env_id.startswith("PlanarBiped"))
SEED = 7


def test_every_planar_biped_id_is_checked():
    assert {"PlanarBiped-v1", "PlanarBipedHardcore-v1", "PlanarBiped-v0", "PlanarBiped-v2"} <= set(
        ENV_IDS
    )
    assert {"PlanarBipedHardcore-v0", "PlanarBipedHardcore-v2"} <= set(ENV_IDS)


def actions(n: int, seed: int = 0, shape: tuple[int, ...] = (4,)) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1.0, 1.0, (n, *shape)).astype(np.float32)


def assert_same(a, b, what: str) -> None:
    assert data_equivalence(a, b, exact=True), what


def walk_together(envs: list, steps: np.ndarray, reset: Callable | None = None) -> int:
    """Step every env with the same actions and assert that all return the same, bit for bit;
    on an episode's end reset them all (``reset(env)``; None: a vector env resets itself).
    Returns how many episodes ended."""
    ended = 0
    for t, action in enumerate(steps):
        out = [env.step(action) for env in envs]
        for other in out[1:]:
            assert_same(out[0], other, f"step {t}")
        done = np.logical_or(out[0][2], out[0][3])
        if np.any(done):
            ended += int(np.sum(done))
            if reset is not None:
                first, *others = [reset(env) for env in envs]
                for other in others:
                    assert_same(first, other, f"reset after step {t}")
    return ended


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_check_env_finds_nothing(env_id):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = gym.make(env_id).unwrapped
        # The render check would open "human"'s viewer window; rgb_array is checked below.
        check_env(env, skip_render_check=True)
        env.close()
    assert [str(w.message) for w in caught if "out of date" not in str(w.message)] == []


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_passive_checker_finds_nothing_over_an_episode(env_id):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = gym.make(env_id)
        assert any(isinstance(w, PassiveEnvChecker) for w in _wrappers(env))
        env.reset(seed=SEED)
        for action in actions(200):
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
        env.close()
    assert [str(w.message) for w in caught if "out of date" not in str(w.message)] == []


def test_rgb_array_frames_pass_the_passive_checker():
    env = gym.make("PlanarBiped-v1", render_mode="rgb_array", width=120, height=80)
    env.reset(seed=SEED)
    env_render_passive_checker(env.unwrapped)
    frame = env.render()
    assert frame.shape == (80, 120, 3) and frame.dtype == np.uint8
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_two_instances_seeded_alike_step_alike(env_id):
    a, b = gym.make(env_id), gym.make(env_id)
    assert_same(a.reset(seed=SEED), b.reset(seed=SEED), "reset")
    # Through episode ends: later resets without a seed go on with each env's generator.
    assert walk_together([a, b], actions(600), reset=lambda env: env.reset()) > 0


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_a_pickled_env_goes_on_exactly_where_the_original_stands(env_id):
    # As Gymnasium's test_pickle_env: a fresh env pickled, then both reset and stepped (here
    # seeded, so that they can be compared, and asserted).
    env = gym.make(env_id)
    fresh = pickle.loads(pickle.dumps(env))
    assert_same(env.reset(seed=SEED), fresh.reset(seed=SEED), "reset of the fresh copy")
    walk_together([env, fresh], actions(20, seed=1))
    # Mid-episode: the copy has the same walker, course, generator and time limit, so it goes
    # on exactly, through the ends of episodes and resets that draw from the generator.
    copies = [pickle.loads(pickle.dumps(env)), copy.deepcopy(env)]
    assert walk_together([env, *copies], actions(1500, seed=2), reset=lambda e: e.reset()) > 0
    for e in (env, fresh, *copies):
        e.close()


def test_a_rendering_env_pickles_and_its_copy_renders_alike():
    env = gym.make("PlanarBiped-v1", render_mode="rgb_array", width=120, height=80)
    env.reset(seed=SEED)
    env.step(np.zeros(4, dtype=np.float32))
    frame = env.render()  # the renderer exists now; the copy makes its own
    twin = pickle.loads(pickle.dumps(env))
    assert twin.unwrapped._view is None
    np.testing.assert_array_equal(twin.render(), frame)
    walk_together([env, twin], actions(50))
    np.testing.assert_array_equal(twin.render(), env.render())
    env.close()
    twin.close()


@pytest.mark.parametrize("env_id", ["PlanarBiped-v1", "PlanarBipedHardcore-v1"])
def test_the_vector_env_deep_copies_and_pickles_and_goes_on_exactly(env_id):
    n = 4
    envs = gym.make_vec(env_id, num_envs=n, max_episode_steps=300)
    fresh = copy.deepcopy(envs)
    assert_same(envs.reset(seed=SEED), fresh.reset(seed=SEED), "reset of the fresh copy")
    walk_together([envs, fresh], actions(10, shape=(n, 4)))
    envs.step(actions(1, seed=3, shape=(n, 4))[0])  # the copies are made mid-episode
    copies = [copy.deepcopy(envs), pickle.loads(pickle.dumps(envs))]
    # Through same-step autoresets (time limits and falls), whose courses and pushes come from
    # each env's generator.
    assert walk_together([envs, *copies], actions(700, seed=4, shape=(n, 4))) > n
    for e in (envs, fresh, *copies):
        e.close()


def _wrappers(env: gym.Env) -> list[gym.Env]:
    found = []
    while isinstance(env, gym.Wrapper):
        found.append(env)
        env = env.env
    return found


def test_the_trainers_vector_env_pickles_and_goes_on_exactly():
    # The agents' own vector env seeds every episode through a callback: it must pickle too
    # (sending a run's env to a worker), and the copy seed its next episodes as the original.
    from agents.vecenv import make_vector_env

    n = 3
    envs = make_vector_env("PlanarBiped-v1", n, seed=5)
    envs.reset()
    walk_together([envs], actions(20, seed=6, shape=(n, 4)))
    copy_ = pickle.loads(pickle.dumps(envs))
    assert walk_together([envs, copy_], actions(700, seed=8, shape=(n, 4))) > n
    envs.close()
    copy_.close()
