"""Memory (``Config.obs_history``): the stacks the networks see in training and evaluation."""

import math

import numpy as np
import pytest
import torch

from agents.checkpoint import load_checkpoint, load_module_state
from agents.config import get_preset
from agents.errors import CheckpointError
from agents.evaluate import Policy, load_policy, run_episodes
from agents.history import ObservationHistory, flat
from agents.networks import Actor, Critic
from agents.normalizer import IdentityNormalizer
from agents.rollout import RolloutBuffer, RolloutCollector
from agents.train import Run, train
from agents.vecenv import make_vector_env

torch.set_num_threads(1)

ENV = "PlanarBiped-v1"
K, D = 3, 24


def test_a_stack_starts_with_its_first_observation_everywhere_and_drops_its_oldest():
    history = ObservationHistory(K, 2, 1)
    history.restart(np.array([[1.0], [5.0]]))
    assert history.frames[:, :, 0].tolist() == [[1, 1, 1], [5, 5, 5]]
    history.push(np.array([[2.0], [6.0]]))
    history.push(np.array([[3.0], [7.0]]))
    history.push(np.array([[4.0], [8.0]]))
    assert history.frames[:, :, 0].tolist() == [[2, 3, 4], [6, 7, 8]]
    last = history.with_last(np.array([[9.0]]), np.array([1]))
    assert last[:, :, 0].tolist() == [[6, 7, 9]]
    assert history.frames[1, :, 0].tolist() == [6, 7, 8]  # left as it was
    history.restart(np.array([[0.0]]), np.array([0]))
    assert history.frames[:, :, 0].tolist() == [[0, 0, 0], [6, 7, 8]]
    assert flat(history.frames).shape == (2, K)
    with pytest.raises(ValueError, match="observation history of shape"):
        history.load(np.zeros((2, K + 1, 1)))


def _expected_stack(newest: np.ndarray, starts: np.ndarray, t: int) -> np.ndarray:
    """The K frames before and at step ``t`` of one env, padded with its episode's first."""
    first = max(s for s in np.flatnonzero(starts[: t + 1]))
    return np.stack([newest[max(t - lag, first)] for lag in range(K - 1, -1, -1)])


def test_training_stacks_hold_each_episodes_own_latest_observations_across_rollouts():
    envs = make_vector_env(ENV, 2, seed=3)
    try:
        actor, critic = Actor(K * D, 4, log_std_init=1.0), Critic(K * D)  # wide: falls
        normalizer = IdentityNormalizer((D,))  # raw frames in the buffer, to check by hand
        collector = RolloutCollector(envs, actor, critic, normalizer, torch.Generator(), K)
        collector.reset()
        rollouts = []
        for _ in range(2):  # the second rollout goes on from the first's stacks
            buf = RolloutBuffer(150, 2, K * D, 4)
            collector.collect(buf, 0)
            rollouts.append(buf)
    finally:
        envs.close()
    obs = np.concatenate([b.obs for b in rollouts]).reshape(300, 2, K, D)
    next_obs = np.concatenate([b.next_obs for b in rollouts]).reshape(300, 2, K, D)
    done = np.concatenate([b.terminated | b.truncated for b in rollouts])
    assert (done.sum(0) >= 2).all()  # random walkers fall: several episodes in each env
    for i in range(2):
        starts = np.concatenate([[True], done[:-1, i]])  # the step after an end starts anew
        newest = obs[:, i, -1]
        for t in range(300):
            np.testing.assert_array_equal(obs[t, i], _expected_stack(newest, starts, t))
            # The true next stack: this one shifted, with the episode's own next observation.
            np.testing.assert_array_equal(next_obs[t, i, :-1], obs[t, i, 1:])
            if not done[t, i] and t + 1 < 300:
                np.testing.assert_array_equal(next_obs[t, i, -1], obs[t + 1, i, -1])
            if done[t, i] and t + 1 < 300:
                assert not np.array_equal(next_obs[t, i, -1], obs[t + 1, i, -1])


def test_evaluation_builds_the_stacks_that_training_does():
    # The same actor, fed one env's observations as training saw them, episode ends included,
    # gives the actions training's batched pass gave: the stacks are the same.
    envs = make_vector_env(ENV, 2, seed=3)
    try:
        actor, critic = Actor(K * D, 4, log_std_init=1.0), Critic(K * D)
        collector = RolloutCollector(
            envs, actor, critic, IdentityNormalizer((D,)), torch.Generator(), K
        )
        collector.reset()
        buf = RolloutBuffer(300, 2, K * D, 4)
        collector.collect(buf, 0)
    finally:
        envs.close()
    done = buf.terminated | buf.truncated
    assert done[:-1].any()
    policy = Policy(actor, IdentityNormalizer((D,)), obs_history=K)
    newest = buf.obs.reshape(300, 2, K, D)[:, :, -1]
    for t in range(300):
        action = policy(newest[t])
        np.testing.assert_allclose(action, np.clip(buf.mu[t], -1, 1), atol=1e-6)
        policy.reset(np.flatnonzero(done[t]))


def _memory_policy(seed: int = 0) -> Policy:
    torch.manual_seed(seed)
    actor = Actor(K * D, 4)
    with torch.no_grad():  # large enough weights that the older frames move the actions
        for p in actor.parameters():
            p.mul_(30.0)
    return Policy(actor, IdentityNormalizer((D,)), obs_history=K)


def test_evaluation_resets_each_rows_stack_where_its_episode_starts():
    # Each episode's return depends on that episode alone, so not on how many envs play:
    # a stack carried over from another episode would change the actions.
    one = run_episodes(_memory_policy(), ENV, 5, seed=11, num_envs=1)
    three = run_episodes(_memory_policy(), ENV, 5, seed=11, num_envs=3)
    assert one.returns == three.returns
    assert len(set(one.returns)) == 5


def test_a_policy_with_memory_sees_its_older_observations_and_forgets_them_on_reset():
    policy = _memory_policy()
    first, second = np.full(D, 0.5, np.float32), np.full(D, -0.5, np.float32)
    fresh = policy(second)
    policy.reset()
    policy(first)
    after_first = policy(second)  # the stack holds first, first, second
    assert not np.array_equal(fresh, after_first)
    policy.reset()
    np.testing.assert_array_equal(policy(second), fresh)
    policy(np.stack([first, first]))  # a new batch size: both rows start
    policy.reset(np.array([1]))
    both = policy(np.stack([second, second]))
    np.testing.assert_array_equal(both[1], fresh)  # row 1 started again
    np.testing.assert_array_equal(both[0], after_first)  # row 0 went on


def test_a_walker_with_memory_trains_saves_and_evaluates_by_path(tmp_path):
    cfg = get_preset("study").replace(env_id=ENV, total_steps=2048, obs_history=K)
    train(cfg, tmp_path / "run", progress=False)
    payload = load_checkpoint(tmp_path / "run")
    assert payload["architecture"]["obs_history"] == K
    assert payload["actor"]["net.0.weight"].shape[1] == K * D
    assert tuple(payload["normalizer"]["shape"]) == (D,)  # one observation's statistics
    policy, _ = load_policy(tmp_path / "run")
    assert policy.obs_history == K
    result = run_episodes(policy, ENV, 2, num_envs=2)
    assert all(np.isfinite(result.returns))
    # Another memory's walker cannot start it: its networks take other stacks.
    with pytest.raises(CheckpointError, match="obs_history"):
        train(
            cfg.replace(obs_history=2, init_from=str(tmp_path / "run")),
            tmp_path / "k2",
            progress=False,
        )


def test_a_walker_without_memory_starts_one_with_it_acting_as_before(tmp_path):
    cfg = get_preset("study").replace(env_id=ENV, obs_history=K, init_from="ppo")
    with Run.start(cfg, tmp_path / "run") as run:
        actor, critic = run.agent.actor, run.agent.critic
    ppo, _ = load_policy("ppo")
    ppo_critic = Critic(D)
    load_module_state(ppo_critic, load_checkpoint("ppo")["critic"], "critic")
    stacks = torch.randn(5, K, D)  # whatever the older frames hold, only the newest counts
    with torch.no_grad():
        torch.testing.assert_close(actor(stacks.flatten(1)), ppo.actor(stacks[:, -1]))
        torch.testing.assert_close(critic(stacks.flatten(1)), ppo_critic(stacks[:, -1]))
    assert actor.net[0].weight.shape == (256, K * D)


@pytest.fixture(scope="module")
def memory_checkpoint(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("memory")
    cfg = get_preset("study").replace(env_id=ENV, total_steps=1024, obs_history=K)
    train(cfg, run_dir, progress=False)
    return run_dir / "checkpoint.pt"


def _set(part: str, key: str, value):
    """A spoiler: ``payload[part][key] = value(old)``, or deleted where ``value`` is None."""

    def spoil(payload):
        if value is None:
            del payload[part][key]
        else:
            payload[part][key] = value(payload[part][key])

    return spoil


HISTORY = "collector history is not a finite float tensor"
SPOILED = {
    "history missing": (_set("collector", "history", None), HISTORY),
    "history of another K": (
        _set("collector", "history", lambda h: torch.zeros(h.shape[0], K + 1, D)), HISTORY,
    ),
    "history in bfloat16": (_set("collector", "history", lambda h: h.bfloat16()), HISTORY),
    "history of NaN": (
        _set("collector", "history", lambda h: torch.full_like(h, math.nan)), HISTORY,
    ),
    "history with grad": (
        _set("collector", "history", lambda h: h.clone().requires_grad_(True)), HISTORY,
    ),
    "latest observations of NaN": (
        _set("collector", "obs_raw", lambda o: torch.full_like(o, math.nan)),
        "collector obs_raw is not a finite float tensor",
    ),
    "architecture without memory": (
        _set("architecture", "obs_history", None),
        "architecture obs_history is 1, its config's 3",
    ),
}  # fmt: skip


@pytest.mark.parametrize("spoiled", SPOILED)
def test_a_checkpoint_whose_memory_cannot_be_stepped_on_is_refused(
    memory_checkpoint, tmp_path, spoiled
):
    spoil, message = SPOILED[spoiled]
    payload = torch.load(memory_checkpoint, weights_only=True)
    spoil(payload)
    torch.save(payload, tmp_path / "bad.pt")
    with pytest.raises(CheckpointError, match=message):
        load_checkpoint(tmp_path / "bad.pt")
