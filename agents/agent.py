"""What learns: actor, critic, observation statistics, curiosity module, and their optimizers."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import torch

from agents.checkpoint import describe_mismatch, load_module_state
from agents.config import Config
from agents.errors import CheckpointError
from agents.history import network_input_dim, widen_to_history
from agents.icm import make_icm
from agents.networks import Actor, Critic
from agents.normalizer import IdentityNormalizer, RunningNormalizer


def architecture(cfg: Config, obs_dim: int, act_dim: int) -> dict[str, Any]:
    """What must match for a checkpoint's weights to fit (compared on load)."""
    arch: dict[str, Any] = {
        "obs_dim": obs_dim,
        "act_dim": act_dim,
        "algo": cfg.algo,
        "actor_hidden": list(cfg.actor_hidden),
        "critic_hidden": list(cfg.critic_hidden),
        "normalize_obs": cfg.normalize_obs,
    }
    if cfg.obs_history > 1:  # absent at 1, so the walkers from before memory still fit
        arch["obs_history"] = cfg.obs_history
    if cfg.algo == "ppo-icm":
        arch.update(
            icm_variant=cfg.icm_variant,
            icm_hidden=list(cfg.icm_hidden),
            icm_feature_dim=cfg.icm_feature_dim,
        )
    return arch


# What a run started from another run's networks must share with it (not the algorithm: a
# PPO walker may start a PPO+ICM run).
_TRANSFERRED = (
    "obs_dim", "act_dim", "obs_history", "actor_hidden", "critic_hidden", "normalize_obs",
)  # fmt: skip


def _transferred(arch: dict[str, Any]) -> dict[str, Any]:
    """``arch``'s entries in ``_TRANSFERRED`` (an architecture without memory has none)."""
    arch = {"obs_history": 1, **arch}
    return {k: arch.get(k) for k in _TRANSFERRED}


def _adam(module: torch.nn.Module, lr: float) -> torch.optim.Adam:
    # fused: one kernel per step for all parameters (measured 1.3-1.9x faster than foreach
    # for these small networks on CPU; torch >= 2.4). A run resumed from a checkpoint saved
    # with foreach keeps foreach (load_state_dict restores the group's settings), and so
    # stays exact.
    return torch.optim.Adam(module.parameters(), lr, fused=True)


@dataclass
class Agent:
    """Everything that learns, with its optimizers."""

    actor: Actor
    critic: Critic
    normalizer: RunningNormalizer
    actor_opt: torch.optim.Optimizer
    critic_opt: torch.optim.Optimizer
    icm: torch.nn.Module | None = None
    icm_opt: torch.optim.Optimizer | None = None

    @classmethod
    def build(cls, cfg: Config, obs_dim: int, act_dim: int) -> Agent:
        """Fresh networks (initialized from the torch global RNG) and Adam optimizers; the
        networks take ``cfg.obs_history`` observations of ``obs_dim`` values."""
        input_dim = network_input_dim(obs_dim, cfg.obs_history)
        actor = Actor(input_dim, act_dim, cfg.actor_hidden, cfg.log_std_init)
        critic = Critic(input_dim, cfg.critic_hidden)
        norm_cls = RunningNormalizer if cfg.normalize_obs else IdentityNormalizer
        agent = cls(
            actor,
            critic,
            norm_cls((obs_dim,), cfg.obs_clip),
            _adam(actor, cfg.actor_lr),
            _adam(critic, cfg.critic_lr),
        )
        if cfg.algo == "ppo-icm":
            agent.icm = make_icm(cfg, input_dim, act_dim)
            agent.icm_opt = _adam(agent.icm, cfg.icm_lr)
        return agent

    def set_learning_rates(self, cfg: Config, fraction: float) -> None:
        """Every optimizer at ``fraction`` of its configured learning rate."""
        pairs = [(self.actor_opt, cfg.actor_lr), (self.critic_opt, cfg.critic_lr)]
        if self.icm_opt is not None:
            pairs.append((self.icm_opt, cfg.icm_lr))
        for opt, lr in pairs:
            for group in opt.param_groups:
                group["lr"] = lr * fraction

    def state_dict(self) -> dict[str, Any]:
        """The checkpoint's agent entries (the curiosity ones None without curiosity)."""
        return {
            "actor": self.actor.state_dict(),
            "critic": self.critic.state_dict(),
            "actor_opt": self.actor_opt.state_dict(),
            "critic_opt": self.critic_opt.state_dict(),
            "icm": self.icm.state_dict() if self.icm is not None else None,
            "icm_opt": self.icm_opt.state_dict() if self.icm_opt is not None else None,
            "normalizer": self.normalizer.state_dict(),
        }

    def start_from(self, payload: dict[str, Any], own_architecture: dict[str, Any]) -> None:
        """Take a checkpoint's actor, critic and observation statistics (``Config.init_from``);
        CheckpointError if their shapes differ from this agent's. A walker without memory
        may start one with memory: its networks read the newest observation alone at first
        (``agents.history.widen_to_history``)."""
        if payload["algo"] == "tqc":
            raise CheckpointError(
                "init_from: a tqc walker's critics are quantile critics of state and action; "
                "a PPO run cannot start from them"
            )
        theirs, ours = _transferred(payload["architecture"]), _transferred(own_architecture)
        actor, critic = payload["actor"], payload["critic"]
        if theirs["obs_history"] == 1 and ours["obs_history"] > 1:
            theirs["obs_history"] = ours["obs_history"]
            actor = widen_to_history(actor, ours["obs_history"])
            critic = widen_to_history(critic, ours["obs_history"])
        if theirs != ours:
            diff = describe_mismatch(theirs, ours)
            raise CheckpointError(f"init_from: the checkpoint's networks do not fit: {diff}")
        load_module_state(self.actor, actor, "actor")
        load_module_state(self.critic, critic, "critic")
        clip = self.normalizer.clip
        self.normalizer.load_state_dict(payload["normalizer"])
        self.normalizer.clip = clip  # this run's obs_clip, not the checkpoint's

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore ``state_dict`` entries; CheckpointError names a part that does not fit."""
        load_module_state(self.actor, state["actor"], "actor")
        load_module_state(self.critic, state["critic"], "critic")
        self.actor_opt.load_state_dict(state["actor_opt"])
        self.critic_opt.load_state_dict(state["critic_opt"])
        if self.icm is not None:
            load_module_state(self.icm, state["icm"], "curiosity module")
            self.icm_opt.load_state_dict(state["icm_opt"])
        self.normalizer.load_state_dict(state["normalizer"])
