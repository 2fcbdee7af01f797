"""Reward scaling (agents.reward_scale): the running std of discounted returns, done right."""

import numpy as np
import pytest
import torch

from agents.errors import CheckpointError
from agents.reward_scale import RewardScaler


def test_rewards_are_divided_by_the_std_of_every_discounted_return_so_far():
    rng = np.random.default_rng(0)
    t, n, gamma = 50, 3, 0.9
    rewards = rng.normal(0.5, 2.0, (t, n))
    done = rng.random((t, n)) < 0.1
    scaler = RewardScaler(n, gamma)
    scaled = scaler.scale(rewards, done)
    # The same returns, one env and one step at a time, restarting after each episode's end.
    seen, g = [], np.zeros(n)
    for i in range(t):
        g = gamma * g + rewards[i]
        seen.extend(g)
        g = np.where(done[i], 0.0, g)
    std = np.sqrt(np.var(seen) + 1e-8)
    np.testing.assert_allclose(scaled, rewards / std, rtol=1e-6)
    assert scaled.dtype == np.float32
    # Not centred: a reward keeps its sign.
    assert np.array_equal(np.sign(scaled), np.sign(rewards))


def test_scaled_rewards_are_clipped():
    scaler = RewardScaler(1, 0.99, clip=2.0)
    rewards = np.array([[0.1], [0.1], [-100.0]])
    scaled = scaler.scale(rewards, np.zeros((3, 1), bool))
    assert scaled[-1, 0] == -2.0 and 0 < scaled[0, 0] < 2.0


def test_state_round_trips_and_refuses_another_env_count():
    rng = np.random.default_rng(1)
    a = RewardScaler(4, 0.99)
    a.scale(rng.normal(size=(8, 4)), np.zeros((8, 4), bool))
    b = RewardScaler(4, 0.99)
    b.load_state_dict(a.state_dict())
    more = rng.normal(size=(5, 4))
    done = np.zeros((5, 4), bool)
    assert np.array_equal(a.scale(more, done), b.scale(more, done))
    state = a.state_dict()
    state["returns"] = torch.zeros(3, dtype=torch.float64)
    with pytest.raises(CheckpointError, match="3 envs"):
        RewardScaler(4, 0.99).load_state_dict(state)
