"""Actor, critic and the diagonal-Gaussian helpers (the study's policy)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import torch
from torch import nn

LOG_2PI = math.log(2.0 * math.pi)


def mlp(in_dim: int, hidden: Sequence[int], out_dim: int, out_gain: float) -> nn.Sequential:
    """Dense relu layers then a linear output layer.

    Orthogonal init (gain sqrt 2 for relu layers, ``out_gain`` for the output), zero biases:
    the study does not give its init, this is the usual PPO choice.  A small actor output gain
    starts the mean near 0 so early actions are mostly exploration noise.
    """
    layers: list[nn.Module] = []
    last = in_dim
    for width in hidden:
        layers += [nn.Linear(last, width), nn.ReLU()]
        last = width
    layers.append(nn.Linear(last, out_dim))
    for layer in layers:
        if isinstance(layer, nn.Linear):
            gain = out_gain if layer is layers[-1] else math.sqrt(2.0)
            nn.init.orthogonal_(layer.weight, gain)
            nn.init.zeros_(layer.bias)
    return nn.Sequential(*layers)


class Actor(nn.Module):
    """Input -> Dense(256, relu) -> Dense(128, relu) -> Dense(act_dim, tanh) = mu;
    log sigma a trainable vector independent of the state."""

    def __init__(
        self,
        obs_dim: int,
        act_dim: int,
        hidden: Sequence[int] = (256, 128),
        log_std_init: float = 0.0,
    ) -> None:
        super().__init__()
        self.net = mlp(obs_dim, hidden, act_dim, out_gain=0.01)
        self.log_std = nn.Parameter(torch.full((act_dim,), float(log_std_init)))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """Mean action mu(s) in [-1, 1]."""
        return torch.tanh(self.net(obs))


class Critic(nn.Module):
    """Input -> Dense(256, relu) -> Dense(128, relu) -> Dense(1) = V(s)."""

    def __init__(self, obs_dim: int, hidden: Sequence[int] = (256, 128)) -> None:
        super().__init__()
        self.net = mlp(obs_dim, hidden, 1, out_gain=1.0)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """V(s), shape (batch,)."""
        return self.net(obs).squeeze(-1)


def gaussian_log_prob(
    actions: torch.Tensor, mu: torch.Tensor, log_std: torch.Tensor
) -> torch.Tensor:
    """log pi(a|s) = -1/2 sum_i ((a_i - mu_i)^2 / sigma_i^2 + 2 log sigma_i) - k/2 log 2pi.

    Summed over the last (action) dimension; ``log_std`` broadcasts against ``mu``.
    """
    k = actions.shape[-1]
    z2 = ((actions - mu) * torch.exp(-log_std)) ** 2
    return -0.5 * (z2 + 2.0 * log_std).sum(-1) - 0.5 * k * LOG_2PI


def gaussian_entropy(log_std: torch.Tensor) -> torch.Tensor:
    """Entropy of the diagonal Gaussian, sum_i (log sigma_i + 1/2 log(2 pi e))."""
    return (log_std + 0.5 * (LOG_2PI + 1.0)).sum(-1)


def gaussian_kl(
    mu_old: torch.Tensor, log_std_old: torch.Tensor, mu: torch.Tensor, log_std: torch.Tensor
) -> torch.Tensor:
    """KL(old || new) of two diagonal Gaussians, summed over the action dimension.

    Exact, because the buffer keeps the old mu and log sigma (the study's buffer layout).
    """
    var_old = torch.exp(2.0 * log_std_old)
    var = torch.exp(2.0 * log_std)
    return (log_std - log_std_old + (var_old + (mu_old - mu) ** 2) / (2.0 * var) - 0.5).sum(-1)
