"""The TQC actor and the agents' ``Actor``, each made from the other.

sb3-contrib's TQC actor is ``latent_pi`` (Linear and ReLU per hidden layer), ``mu`` (a Linear)
and a ``log_std`` head, acting tanh(mu(latent)) when deterministic; ``agents.networks.Actor``
is the same Linear and ReLU layers in one ``net`` with a tanh, and a log sigma of its own. So a
TQC walker is saved as an ``Actor`` (``agents_actor``) with what else its policy needs
(``tqc_parts``), and a walker of this project starts a TQC actor, a TQC walker the whole
policy and critics (``warm_start``, ``Config.init_from``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import torch

from agents.checkpoint import TQC_LOG_ALPHA, TQC_LOG_STD, load_module_state
from agents.config import Config
from agents.errors import CheckpointError
from agents.history import FIRST_LAYER, widen_to_history
from agents.networks import Actor
from agents.normalizer import RunningNormalizer

if TYPE_CHECKING:
    from sb3_contrib import TQC


def sb3_key(key: str, hidden_layers: int) -> str:
    """The TQC actor's name for the ``Actor`` parameter ``key`` (``net.I.weight`` or
    ``.bias``; ``agents.networks.mlp`` puts its Linears at 0, 2, ..., the last one at
    2 x ``hidden_layers``)."""
    index, name = key.removeprefix("net.").split(".")
    return f"mu.{name}" if int(index) == 2 * hidden_layers else f"latent_pi.{index}.{name}"


def blank_actor(input_dim: int, act_dim: int, hidden: Sequence[int]) -> Actor:
    """An ``Actor`` whose weights are about to be replaced: its initialization draws from a
    fork of torch's generator, so a run's draws stay as they were."""
    with torch.random.fork_rng(devices=[]):
        return Actor(input_dim, act_dim, hidden)


def agents_actor(model: TQC, cfg: Config, input_dim: int, act_dim: int) -> Actor:
    """The TQC actor's mean as an ``agents.networks.Actor`` (the same layers and tanh; its
    log sigma, which TQC computes from the state, is left at 0 and not used)."""
    actor = blank_actor(input_dim, act_dim, cfg.actor_hidden)
    theirs, hidden = model.actor.state_dict(), len(cfg.actor_hidden)
    ours = {k: theirs[sb3_key(k, hidden)] for k in actor.state_dict() if k.startswith("net.")}
    actor.load_state_dict({**ours, "log_std": torch.zeros(act_dim)})
    return actor


def warm_start(model: TQC, walker: dict[str, Any], cfg: Config) -> None:
    """Make the TQC actor ``walker``'s actor (``Config.init_from``, a checkpoint's payload):
    the same layers, its observation standardization folded into the first one (exact but
    where the walker clipped beyond ``obs_clip`` standard deviations), and its log sigma as
    the bias of TQC's log-sigma head, whose weights start at 0 (the walker's noise, put
    before the squash). A walker without memory starts one with memory as in a PPO run
    (``agents.history.widen_to_history``). A PPO walker's critic is of states alone, so the
    critics stay fresh; a TQC walker's quantile critics come with it (``take_tqc_parts``).
    CheckpointError if the actor does not fit."""
    arch = walker["architecture"]
    theirs_k = arch.get("obs_history", 1)
    fits = (
        list(arch["actor_hidden"]) == list(cfg.actor_hidden)
        and theirs_k in (1, cfg.obs_history)
        and model.actor.mu.out_features == arch["act_dim"]
        and model.observation_space.shape[0] == arch["obs_dim"] * cfg.obs_history
    )
    if not fits:
        raise CheckpointError(
            f"init_from: the walker's actor ({arch['obs_dim']} observations x {theirs_k}, "
            f"layers {list(arch['actor_hidden'])}, {arch['act_dim']} actions) does not fit "
            "this run's (--actor-hidden "
            f"{' '.join(map(str, cfg.actor_hidden))}, --obs-history {cfg.obs_history})"
        )
    state = dict(walker["actor"])
    if theirs_k < cfg.obs_history:
        state = widen_to_history(state, cfg.obs_history)
    stats = RunningNormalizer((arch["obs_dim"],))
    stats.load_state_dict(walker["normalizer"])
    if stats.count:  # standardized: W (x - mean) / std + b = (W / std) x + b - (W / std) mean
        std = torch.as_tensor(np.tile(stats.std, cfg.obs_history), dtype=torch.float64)
        mean = torch.as_tensor(np.tile(stats.mean, cfg.obs_history), dtype=torch.float64)
        weight = state[FIRST_LAYER].double() / std
        bias = FIRST_LAYER.replace("weight", "bias")
        state[bias] = (state[bias].double() - weight @ mean).float()
        state[FIRST_LAYER] = weight.float()
    ours, hidden = model.actor.state_dict(), len(cfg.actor_hidden)
    ours.update({sb3_key(k, hidden): v.clone() for k, v in state.items() if k.startswith("net.")})
    ours["log_std.weight"] = torch.zeros_like(ours["log_std.weight"])
    ours["log_std.bias"] = state["log_std"].clone()
    model.actor.load_state_dict(ours)
    if walker["algo"] == "tqc":
        take_tqc_parts(model, walker, cfg)


def tqc_parts(model: TQC) -> dict[str, Any]:
    """What a TQC walker keeps beside its ``Actor`` to start another run as it stood: its
    state-dependent log-sigma head and its entropy coefficient (checkpoint keys)."""
    return {
        TQC_LOG_STD: {k: v.clone() for k, v in model.actor.log_std.state_dict().items()},
        TQC_LOG_ALPHA: model.log_ent_coef.detach().clone(),
    }


def take_tqc_parts(model: TQC, walker: dict[str, Any], cfg: Config) -> None:
    """A TQC walker's critics (as critics and their targets), log-sigma head and entropy
    coefficient, on top of its actor's layers (``warm_start``): the run goes on from the
    walker's policy and values on courses of its own, with a fresh replay buffer. A walker
    saved before these were kept (``tqc_parts``) starts with sigma 1 and ``ent_coef_init``.
    CheckpointError where its memory or critics differ from the run's."""
    theirs = walker["architecture"]
    if theirs.get("obs_history", 1) != cfg.obs_history or list(theirs["critic_hidden"]) != list(
        cfg.critic_hidden
    ):
        raise CheckpointError(
            f"init_from: a tqc walker's critics ({theirs.get('obs_history', 1)} observations, "
            f"layers {list(theirs['critic_hidden'])}) start a run of the same only "
            f"(--obs-history {cfg.obs_history}, --critic-hidden "
            f"{' '.join(map(str, cfg.critic_hidden))})"
        )
    load_module_state(model.critic, walker["critic"], "critic")
    model.critic_target.load_state_dict(model.critic.state_dict())
    if TQC_LOG_STD in walker:
        load_module_state(model.actor.log_std, walker[TQC_LOG_STD], TQC_LOG_STD)
        with torch.no_grad():
            model.log_ent_coef.copy_(walker[TQC_LOG_ALPHA])
