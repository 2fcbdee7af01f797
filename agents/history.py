"""Memory as a stack of the latest observations (``Config.obs_history``).

The lidar looks only ahead, so a walker that has just passed a stump no longer sees it; with
the last k observations it sees what it saw. The networks get the k frames side by side, oldest
first; a new episode starts with its first observation in every frame (Gymnasium's
``FrameStackObservation(padding_type="reset")``), so nothing of the last episode leaks in.

The stack lives beside the env, not in it: training (``agents.rollout``), validation and
evaluation (``agents.evaluate.Policy``) keep one per env copy, it is reset where an episode
starts and carried across rollout boundaries and checkpoints. The observation statistics stay
those of one observation and standardize every frame alike, so k = 1 is the plain walker bit
for bit.
"""

from __future__ import annotations

from typing import Any

import numpy as np


def network_input_dim(obs_dim: int, obs_history: int) -> int:
    """What actor and critic take: ``obs_history`` observations of ``obs_dim`` values."""
    return obs_dim * obs_history


class ObservationHistory:
    """The latest ``length`` raw observations of each of ``num_envs`` envs, oldest first."""

    def __init__(self, length: int, num_envs: int, obs_dim: int) -> None:
        self.frames = np.zeros((num_envs, length, obs_dim), np.float32)

    def restart(self, obs: np.ndarray, rows: np.ndarray | None = None) -> None:
        """New episodes in ``rows`` (every env when None), at their first observations ``obs``
        (one per row): every frame is that observation."""
        rows = slice(None) if rows is None else rows
        self.frames[rows] = np.asarray(obs, np.float32)[:, None, :]

    def push(self, obs: np.ndarray) -> None:
        """Every env's next observation: the oldest frame drops out."""
        self.frames[:, :-1] = self.frames[:, 1:]
        self.frames[:, -1] = obs

    def with_last(self, obs: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """A copy of ``rows``' frames with ``obs`` as their newest (the stack is unchanged).

        For the rows whose episodes just ended: ``push`` gave them the next episode's first
        observation, and with the finished episode's final one instead this is its last stack.
        """
        frames = self.frames[rows].copy()
        frames[:, -1] = obs
        return frames

    def load(self, frames: np.ndarray) -> None:
        """Saved frames (a checkpoint's) in place of these; ValueError if their shape differs."""
        frames = np.asarray(frames, np.float32)
        if frames.shape != self.frames.shape:
            raise ValueError(
                f"observation history of shape {frames.shape}, this run's is {self.frames.shape}"
            )
        self.frames = frames.copy()


# The state-dict key of actor's and critic's first layer (``agents.networks.mlp``).
FIRST_LAYER = "net.0.weight"


def widen_to_history(state: dict[str, Any], obs_history: int) -> dict[str, Any]:
    """A one-observation network's state (an actor's or critic's ``state_dict``) for a network
    that takes ``obs_history`` observations: its first layer reads the newest frame with the
    old weights and the older frames with zeros, so the walker acts as before until it learns
    to use what it saw (``Config.init_from`` of a walker without memory)."""
    weight = state[FIRST_LAYER]
    wide = weight.new_zeros(weight.shape[0], weight.shape[1] * obs_history)
    wide[:, -weight.shape[1] :] = weight
    return {**state, FIRST_LAYER: wide}


def flat(frames: np.ndarray) -> np.ndarray:
    """(..., k, d) frames as the networks' (..., k * d) input."""
    return frames.reshape(*frames.shape[:-2], -1)
