"""Running mean / std observation standardization (Welford / Chan et al. batch form)."""

from __future__ import annotations

import numpy as np
import torch


class RunningNormalizer:
    """Standardizes observations with running statistics, then clips.

    Statistics are float64 and updated with the parallel-variance formula of Chan et al.
    (Welford's online algorithm generalized to merging batches), so one update per vector
    step costs one numpy call however many envs there are.  The statistics are part of the
    policy: saved in checkpoints, loaded for evaluation, and ``frozen`` there.
    """

    def __init__(self, shape: tuple[int, ...], clip: float = 10.0, eps: float = 1e-8) -> None:
        self.shape = tuple(shape)
        self.clip = float(clip)
        self.eps = float(eps)
        self.count = 0
        self.mean = np.zeros(self.shape, np.float64)
        self.m2 = np.zeros(self.shape, np.float64)  # sum of squared deviations
        self.frozen = False

    @property
    def var(self) -> np.ndarray:
        """Population variance of everything seen so far."""
        return self.m2 / self.count if self.count else np.ones(self.shape)

    @property
    def std(self) -> np.ndarray:
        return np.sqrt(self.var + self.eps)

    def update(self, batch: np.ndarray) -> None:
        """Fold a batch of observations (shape (n, *shape)) into the statistics."""
        if self.frozen:
            return
        batch = np.asarray(batch, np.float64).reshape(-1, *self.shape)
        n = batch.shape[0]
        if n == 0:
            return
        b_mean = batch.mean(0)
        b_m2 = ((batch - b_mean) ** 2).sum(0)
        self._merge(n, b_mean, b_m2)

    def _merge(self, n: int, b_mean: np.ndarray, b_m2: np.ndarray) -> None:
        if n == 0:
            return
        total = self.count + n
        delta = b_mean - self.mean
        self.mean = self.mean + delta * (n / total)
        self.m2 = self.m2 + b_m2 + delta**2 * (self.count * n / total)
        self.count = total

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        """Standardized and clipped float32 copy of ``obs``."""
        if self.count == 0:
            return np.clip(np.asarray(obs, np.float32), -self.clip, self.clip)
        out = (np.asarray(obs, np.float64) - self.mean) / self.std
        return np.clip(out, -self.clip, self.clip).astype(np.float32)

    def state_dict(self) -> dict[str, torch.Tensor | int | float | list[int]]:
        # Tensors and plain numbers only, so checkpoints load with torch.load(weights_only=True).
        return {
            "shape": list(self.shape),
            "count": int(self.count),
            "mean": torch.from_numpy(self.mean.copy()),
            "m2": torch.from_numpy(self.m2.copy()),
            "clip": self.clip,
            "eps": self.eps,
        }

    def load_state_dict(self, state: dict) -> None:
        if tuple(state["shape"]) != self.shape:
            raise ValueError(
                f"normalizer shape {tuple(state['shape'])} does not match {self.shape}"
            )
        self.count = int(state["count"])
        self.mean = state["mean"].numpy().astype(np.float64).copy()
        self.m2 = state["m2"].numpy().astype(np.float64).copy()
        self.clip = float(state["clip"])
        self.eps = float(state["eps"])


class IdentityNormalizer(RunningNormalizer):
    """Used when ``normalize_obs`` is off: never updates, only casts (keeps one code path)."""

    def update(self, batch: np.ndarray) -> None:
        return

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        return np.asarray(obs, np.float32)
