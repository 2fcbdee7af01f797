"""Generalized advantage estimation (Schulman et al. 2016) as a pure function."""

from __future__ import annotations

import numpy as np


def compute_gae(
    rewards: np.ndarray,
    values: np.ndarray,
    next_values: np.ndarray,
    terminated: np.ndarray,
    truncated: np.ndarray,
    gamma: float,
    lam: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Advantages and value targets (returns) for a rollout of shape (T, N).

    ``next_values[t]`` is V(s'_t) of the *true* next state of transition t: for a step that
    ended an episode that is V(final observation), not V(reset observation).

        delta_t = r_t + gamma * (1 - terminated_t) * V(s'_t) - V(s_t)
        A_t     = delta_t + gamma * lam * (1 - done_t) * A_{t+1},   done = terminated | truncated

    So termination does not bootstrap (the future is worth 0), a time-limit truncation
    bootstraps from V(final observation), and neither lets advantages leak across the episode
    boundary.  The last row bootstraps through its ``next_values`` (A_T = 0).
    Returns (advantages, returns = advantages + values), both float32.
    """
    rewards = np.asarray(rewards, np.float64)
    values = np.asarray(values, np.float64)
    next_values = np.asarray(next_values, np.float64)
    not_term = 1.0 - np.asarray(terminated, np.float64)
    not_done = 1.0 - np.logical_or(terminated, truncated).astype(np.float64)
    deltas = rewards + gamma * not_term * next_values - values
    advantages = np.zeros_like(deltas)
    last = np.zeros(deltas.shape[1:], np.float64)
    for t in range(deltas.shape[0] - 1, -1, -1):
        last = deltas[t] + gamma * lam * not_done[t] * last
        advantages[t] = last
    return advantages.astype(np.float32), (advantages + values).astype(np.float32)
