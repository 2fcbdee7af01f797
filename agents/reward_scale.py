"""Reward scaling by the running spread of the discounted return (``Config.normalize_rewards``).

The idea of Stable-Baselines3's ``VecNormalize(norm_reward=True)`` and Gymnasium's
``NormalizeReward``, which RL Zoo's BipedalWalker-v3 PPO uses: each env keeps its discounted
return ``G_t = gamma * G_{t-1} + r_t`` (restarting after an episode ends), a running variance of
those returns is kept, and the rewards the learner sees are divided by its standard deviation
(not centred, so a reward's sign stays) and clipped. The critic then learns values of order
one whatever the task's reward scale: here a fall's -100 against about 0.3 a step of walking.
One difference: those wrappers divide each step's reward by the std of that moment; here the
statistics take in a whole rollout's returns first and the rollout is divided by the std they
end with (one numpy pass per update, no Python per step).

Training only: episode returns in the logs, evaluation and every reported score are the env's
own rewards; the value columns of ``updates.csv`` (value, value_target, advantage) are then in
the scaled units. The state is part of a run's checkpoint, so a resumed run scales as an
uninterrupted one.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch

from agents.errors import CheckpointError
from agents.normalizer import RunningNormalizer


class RewardScaler:
    """Divides a rollout's rewards by the running std of each env's discounted return."""

    def __init__(self, num_envs: int, gamma: float, clip: float = 10.0) -> None:
        self.gamma = float(gamma)
        self.clip = float(clip)
        self.returns = np.zeros(num_envs, np.float64)  # each env's G_t, under way
        self.stats = RunningNormalizer((1,))  # of every env's G_t alike

    def scale(self, rewards: np.ndarray, done: np.ndarray) -> np.ndarray:
        """The (T, N) rollout's rewards scaled, float32; ``done`` marks the steps that ended an
        episode (terminated or truncated). The statistics take in every step's returns first,
        then the whole rollout is divided by the std they end with."""
        for t in range(rewards.shape[0]):
            self.returns = self.gamma * self.returns + rewards[t]
            self.stats.update(self.returns[:, None])
            self.returns[done[t]] = 0.0
        scaled = np.asarray(rewards, np.float64) / self.stats.std
        return np.clip(scaled, -self.clip, self.clip).astype(np.float32)

    def state_dict(self) -> dict[str, Any]:
        return {"returns": torch.from_numpy(self.returns.copy()), "stats": self.stats.state_dict()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        returns = state["returns"].numpy().astype(np.float64)
        if returns.shape != self.returns.shape:
            raise CheckpointError(
                f"reward scaler holds {returns.shape[0]} envs' returns, the run has "
                f"{self.returns.shape[0]}"
            )
        self.returns = returns.copy()
        self.stats.load_state_dict(state["stats"])
