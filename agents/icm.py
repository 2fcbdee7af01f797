"""Curiosity modules: the study's forward model, and the full ICM of Pathak et al. 2017.

Both work on standardized observations (the same normalizer as the policy), so the
prediction error is not dominated by whichever observation entries have the largest units.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from torch import nn

from agents.config import Config
from agents.networks import mlp


def _half_sq_norm(x: torch.Tensor) -> torch.Tensor:
    return 0.5 * (x**2).sum(-1)


class _Curiosity(nn.Module):
    """Shared by both variants: the intrinsic reward is eta times the forward model's error."""

    eta: float

    def forward_error(self, s: torch.Tensor, a: torch.Tensor, s_next: torch.Tensor) -> torch.Tensor:
        raise NotImplementedError

    @torch.no_grad()
    def intrinsic_reward(
        self, s: torch.Tensor, a: torch.Tensor, s_next: torch.Tensor
    ) -> torch.Tensor:
        return self.eta * self.forward_error(s, a, s_next)


class ForwardCuriosity(_Curiosity):
    """The study's module: f(s_t, a_t) -> s_{t+1}, Dense 256 relu -> 256 relu -> obs_dim.

    L_F = 1/2 ||f(s, a) - s'||^2;  r_i = eta/2 ||f(s, a) - s'||^2.
    """

    def __init__(
        self, obs_dim: int, act_dim: int, hidden: Sequence[int] = (256, 256), eta: float = 0.1
    ) -> None:
        super().__init__()
        self.eta = float(eta)
        self.forward_model = mlp(obs_dim + act_dim, hidden, obs_dim, out_gain=1.0)

    def forward_error(self, s: torch.Tensor, a: torch.Tensor, s_next: torch.Tensor) -> torch.Tensor:
        """Per-transition 1/2 ||f(s, a) - s'||^2, shape (batch,)."""
        return _half_sq_norm(self.forward_model(torch.cat([s, a], -1)) - s_next)

    def loss(
        self, s: torch.Tensor, a: torch.Tensor, s_next: torch.Tensor
    ) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        l_f = self.forward_error(s, a, s_next).mean()
        return l_f, {"icm_forward_loss": l_f.detach()}


class PathakICM(_Curiosity):
    """ICM of Pathak et al. 2017 for continuous actions.

    Encoder phi: obs -> Dense(h, relu) -> feature_dim.  Inverse model g(phi(s), phi(s')) -> a:
    Dense(h, relu) -> act_dim (tanh, actions lie in [-1, 1]), trained by regression
    L_I = 1/2 ||g - a||^2.  Forward model in feature space f(phi(s), a) -> phi(s'), trained by
    L_F = 1/2 ||f - phi(s')||^2.  Total loss (1 - beta) L_I + beta L_F.  The features are
    detached in L_F so phi is shaped by the inverse model only (it cannot collapse phi to a
    constant to make the forward error vanish).  r_i = eta/2 ||f - phi(s')||^2.
    """

    def __init__(
        self,
        obs_dim: int,
        act_dim: int,
        hidden: Sequence[int] = (256, 256),
        feature_dim: int = 64,
        eta: float = 0.1,
        beta: float = 0.2,
    ) -> None:
        super().__init__()
        self.eta = float(eta)
        self.beta = float(beta)
        self.encoder = mlp(obs_dim, hidden[:1], feature_dim, out_gain=1.0)
        self.inverse_model = mlp(2 * feature_dim, hidden[:1], act_dim, out_gain=1.0)
        self.forward_model = mlp(feature_dim + act_dim, hidden, feature_dim, out_gain=1.0)

    def forward_error(self, s: torch.Tensor, a: torch.Tensor, s_next: torch.Tensor) -> torch.Tensor:
        phi, phi_next = self.encoder(s).detach(), self.encoder(s_next).detach()
        return _half_sq_norm(self.forward_model(torch.cat([phi, a], -1)) - phi_next)

    def loss(
        self, s: torch.Tensor, a: torch.Tensor, s_next: torch.Tensor
    ) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        phi, phi_next = self.encoder(s), self.encoder(s_next)
        a_pred = torch.tanh(self.inverse_model(torch.cat([phi, phi_next], -1)))
        l_i = _half_sq_norm(a_pred - a).mean()
        l_f = self.forward_error(s, a, s_next).mean()
        total = (1.0 - self.beta) * l_i + self.beta * l_f
        return total, {"icm_forward_loss": l_f.detach(), "icm_inverse_loss": l_i.detach()}


def make_icm(cfg: Config, obs_dim: int, act_dim: int) -> nn.Module:
    """The curiosity module the config asks for."""
    if cfg.icm_variant == "forward":
        return ForwardCuriosity(obs_dim, act_dim, cfg.icm_hidden, cfg.icm_eta)
    return PathakICM(
        obs_dim, act_dim, cfg.icm_hidden, cfg.icm_feature_dim, cfg.icm_eta, cfg.icm_beta
    )
