"""PPO losses and the K-epoch minibatch update (Schulman et al. 2017)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

from agents.config import Config
from agents.networks import Actor, Critic, gaussian_entropy, gaussian_kl, gaussian_log_prob


def clipped_surrogate_loss(
    ratio: torch.Tensor, advantages: torch.Tensor, clip_eps: float
) -> torch.Tensor:
    """-E[min(r A, clip(r, 1 - eps, 1 + eps) A)]: the PPO objective, negated for minimizing."""
    unclipped = ratio * advantages
    clipped = torch.clamp(ratio, 1.0 - clip_eps, 1.0 + clip_eps) * advantages
    return -torch.min(unclipped, clipped).mean()


def value_loss(values: torch.Tensor, returns: torch.Tensor) -> torch.Tensor:
    """Mean squared error of V(s) against the GAE value targets (discounted returns)."""
    return ((values - returns) ** 2).mean()


def explained_variance(values: np.ndarray, returns: np.ndarray) -> float:
    """1 - Var(returns - values) / Var(returns); nan when the returns are constant."""
    var = float(np.var(returns))
    return float("nan") if var == 0.0 else 1.0 - float(np.var(returns - values)) / var


@dataclass
class Batch:
    """One update's transitions, flattened to (batch, ...) torch tensors."""

    obs: torch.Tensor
    actions: torch.Tensor
    mu_old: torch.Tensor
    log_std_old: torch.Tensor
    advantages: torch.Tensor
    returns: torch.Tensor
    next_obs: torch.Tensor
    """True next (standardized) state, for the curiosity module."""


def ppo_update(
    cfg: Config,
    actor: Actor,
    critic: Critic,
    actor_opt: torch.optim.Optimizer,
    critic_opt: torch.optim.Optimizer,
    batch: Batch,
    rng: np.random.Generator,
    icm: nn.Module | None = None,
    icm_opt: torch.optim.Optimizer | None = None,
) -> dict[str, float]:
    """``update_epochs`` passes over ``batch`` in shuffled minibatches.

    Actor (mean net + log sigma) and critic have separate Adam optimizers, as in the study;
    the curiosity module, if any, trains on the same minibatches.  Returns mean statistics.
    """
    n = batch.obs.shape[0]
    with torch.no_grad():
        logp_old = gaussian_log_prob(batch.actions, batch.mu_old, batch.log_std_old)
        # The forward model sees the action the env actually applied (clipped to the box).
        env_actions = batch.actions.clamp(-1.0, 1.0)
    # Statistics stay tensors until the end: a float() per minibatch and name costs more
    # than the small networks' matmuls.
    sums: dict[str, torch.Tensor] = {}
    count = 0
    opts: list[torch.optim.Optimizer] = [actor_opt, critic_opt]
    modules: list[nn.Module] = [actor, critic]
    if icm is not None and icm_opt is not None:
        opts.append(icm_opt)
        modules.append(icm)
    else:
        icm = None

    def add(name: str, value: torch.Tensor) -> None:
        sums[name] = sums[name] + value if name in sums else value.detach().clone()

    for _epoch in range(cfg.update_epochs):
        epoch_kl, epoch_minibatches = 0.0, 0
        perm = torch.from_numpy(rng.permutation(n))
        for start in range(0, n, cfg.minibatch_size):
            idx = perm[start : start + cfg.minibatch_size]
            obs = batch.obs[idx]
            adv = batch.advantages[idx]
            if cfg.normalize_advantages and adv.numel() > 1:
                adv = (adv - adv.mean()) / (adv.std() + 1e-8)

            mu = actor(obs)
            logp = gaussian_log_prob(batch.actions[idx], mu, actor.log_std)
            ratio = torch.exp(logp - logp_old[idx])
            pg_loss = clipped_surrogate_loss(ratio, adv, cfg.clip_eps)
            entropy = gaussian_entropy(actor.log_std)
            v_loss = value_loss(critic(obs), batch.returns[idx])
            loss = pg_loss - cfg.ent_coef * entropy + v_loss
            if icm is not None:
                icm_loss, parts = icm.loss(obs, env_actions[idx], batch.next_obs[idx])
                loss = loss + icm_loss
            # One backward pass for all networks: their parameters are disjoint and their
            # inputs are constants here, so each still gets exactly the gradient of its own
            # loss, and each keeps its own Adam optimizer and learning rate.
            for opt in opts:
                opt.zero_grad(set_to_none=True)
            loss.backward()
            for opt, module in zip(opts, modules, strict=True):
                if cfg.max_grad_norm is not None:
                    nn.utils.clip_grad_norm_(module.parameters(), cfg.max_grad_norm)
                opt.step()

            with torch.no_grad():
                add("policy_loss", pg_loss)
                add("value_loss", v_loss)
                add("entropy", entropy)
                kl = gaussian_kl(batch.mu_old[idx], batch.log_std_old[idx], mu, actor.log_std)
                add("approx_kl", kl.mean())
                epoch_kl = epoch_kl + kl.mean()
                epoch_minibatches += 1
                add("clip_fraction", ((ratio - 1.0).abs() > cfg.clip_eps).float().mean())
                if icm is not None:
                    for name, value in parts.items():
                        add(name, value)
            count += 1
        # CleanRL's target_kl: a policy that has moved this far stops this update's epochs.
        if cfg.target_kl is not None and float(epoch_kl) / epoch_minibatches > cfg.target_kl:
            break
    return {name: float(total) / count for name, total in sums.items()}
