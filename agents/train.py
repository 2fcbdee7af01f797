"""The training loop: collect -> (curiosity) -> GAE -> PPO update -> log -> checkpoint.

Reproducibility and resume
--------------------------
Every source of randomness has its own seeded generator and is saved in checkpoints:
network init (torch global RNG, seeded once), action noise (a torch.Generator), minibatch
order (a numpy Generator), and the environments, whose episodes are seeded from
(seed, global episode number) by ``agents.vecenv``.  Checkpoints are taken only at update
boundaries (after an update, before the next rollout) and also store the exact env state
(each env's episode number and the actions of its unfinished episode, replayed on resume).
So ``train --resume`` continues bit for bit as if the run had never stopped: a resumed run
ends with the same parameters as an uninterrupted one (tested), with no extra env resets in
either.  Same seed + same machine + same ``torch_threads`` = same result.
"""

from __future__ import annotations

import csv
import json
import random
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tqdm import tqdm

from agents.checkpoint import (
    CHECKPOINT_NAME,
    load_checkpoint,
    load_module_state,
    save_checkpoint,
)
from agents.config import Config
from agents.errors import CheckpointError, EnvStateError, UsageError
from agents.gae import compute_gae
from agents.icm import make_icm
from agents.networks import Actor, Critic
from agents.normalizer import IdentityNormalizer, RunningNormalizer
from agents.ppo import Batch, explained_variance, ppo_update
from agents.rollout import Episode, RolloutBuffer, RolloutCollector
from agents.vecenv import (
    check_spaces,
    get_env_state,
    make_vector_env,
    restart_env_episodes,
    set_env_state,
)

EPISODE_FIELDS = [
    "episode",
    "global_step",
    "env_index",
    "return",
    "length",
    "fallen",
    "terminated",
    "time_s",
]
UPDATE_FIELDS = [
    "update",
    "global_step",
    "episodes",
    "time_s",
    "steps_per_second",
    "value",
    "value_target",
    "advantage",
    "entropy",
    "policy_loss",
    "value_loss",
    "approx_kl",
    "clip_fraction",
    "explained_variance",
    "intrinsic_reward",
    "icm_forward_loss",
    "icm_inverse_loss",
]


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
    if cfg.algo == "ppo-icm":
        arch.update(
            icm_variant=cfg.icm_variant,
            icm_hidden=list(cfg.icm_hidden),
            icm_feature_dim=cfg.icm_feature_dim,
        )
    return arch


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


def _set_learning_rates(cfg: Config, agent: Agent, fraction: float) -> None:
    """Every optimizer at ``fraction`` of its configured learning rate."""
    pairs = [(agent.actor_opt, cfg.actor_lr), (agent.critic_opt, cfg.critic_lr)]
    if agent.icm_opt is not None:
        pairs.append((agent.icm_opt, cfg.icm_lr))
    for opt, lr in pairs:
        for group in opt.param_groups:
            group["lr"] = lr * fraction


def _adam(module: torch.nn.Module, lr: float) -> torch.optim.Adam:
    # fused: one kernel per step for all parameters (measured 1.3-1.9x faster than foreach
    # for these small networks on CPU; torch >= 2.4). A run resumed from a checkpoint saved
    # with foreach keeps foreach (load_state_dict restores the group's settings), and so
    # stays exact.
    return torch.optim.Adam(module.parameters(), lr, fused=True)


def build_agent(cfg: Config, obs_dim: int, act_dim: int) -> Agent:
    """Fresh networks (initialized from the torch global RNG) and Adam optimizers."""
    actor = Actor(obs_dim, act_dim, cfg.actor_hidden, cfg.log_std_init)
    critic = Critic(obs_dim, cfg.critic_hidden)
    normalizer = (
        RunningNormalizer((obs_dim,), cfg.obs_clip)
        if cfg.normalize_obs
        else IdentityNormalizer((obs_dim,), cfg.obs_clip)
    )
    agent = Agent(
        actor,
        critic,
        normalizer,
        _adam(actor, cfg.actor_lr),
        _adam(critic, cfg.critic_lr),
    )
    if cfg.algo == "ppo-icm":
        agent.icm = make_icm(cfg, obs_dim, act_dim)
        agent.icm_opt = _adam(agent.icm, cfg.icm_lr)
    return agent


def _rng_state(sampler: torch.Generator, mb_rng: np.random.Generator) -> dict[str, Any]:
    np_state = np.random.get_state()  # noqa: NPY002 -- saved for third-party code using it
    return {
        "python": random.getstate(),
        "numpy": (np_state[0], np_state[1].tolist(), *np_state[2:]),
        "torch": torch.get_rng_state(),
        "sampler": sampler.get_state(),
        "minibatch": mb_rng.bit_generator.state,
    }


def _set_rng_state(
    state: dict[str, Any], sampler: torch.Generator, mb_rng: np.random.Generator
) -> None:
    random.setstate(state["python"])
    name, key, *rest = state["numpy"]
    np.random.set_state((name, np.asarray(key, np.uint32), *rest))  # noqa: NPY002
    torch.set_rng_state(state["torch"])
    sampler.set_state(state["sampler"])
    mb_rng.bit_generator.state = state["minibatch"]


def _truncate_csv(path: Path, key: str, keep_upto: int) -> None:
    """Drop rows logged after the checkpoint we resume from (they will be logged again)."""
    if not path.exists():
        return
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
        fieldnames = rows[0].keys() if rows else None
    if fieldnames is None:
        return
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(fieldnames))
        w.writeheader()
        w.writerows(r for r in rows if int(r[key]) <= keep_upto)


def _open_csv(path: Path, fields: list[str]) -> tuple[Any, csv.DictWriter]:
    new = not path.exists() or path.stat().st_size == 0
    f = open(path, "a", newline="")  # noqa: SIM115 -- closed by the training loop
    w = csv.DictWriter(f, fieldnames=fields)
    if new:
        w.writeheader()
    return f, w


def train(
    cfg: Config,
    run_dir: str | Path,
    *,
    resume: bool = False,
    progress: bool = True,
    log: Callable[[str], None] = print,
    on_update: Callable[[dict[str, Any]], None] | None = None,
) -> dict[str, Any]:
    """Train (or, with ``resume``, continue) the run in ``run_dir``; return a summary.

    On resume ``cfg`` is ignored except for ``total_steps`` (to extend a run); everything
    else comes from the checkpoint.  ``on_update``, if given, is called after every update
    (logs flushed) with that update's ``updates.csv`` row plus ``recent_mean_return`` (mean
    return of the last 100 episodes, NaN before the first); ``agents.sweep`` reports it to
    Ray Tune.
    """
    run_dir = Path(run_dir)
    ckpt_path = run_dir / CHECKPOINT_NAME
    payload = None
    if resume:
        payload = load_checkpoint(run_dir)
        cfg = Config.from_dict(payload["config"]).replace(total_steps=cfg.total_steps)
    else:
        if ckpt_path.exists():
            raise UsageError(
                f"{run_dir} already holds a run; use --resume {run_dir} to continue "
                "it, or choose another --out"
            )
        run_dir.mkdir(parents=True, exist_ok=True)
    cfg.validate()
    (run_dir / "config.json").write_text(json.dumps(cfg.to_dict(), indent=2) + "\n")

    torch.set_num_threads(cfg.torch_threads)  # on purpose: see Config.torch_threads
    random.seed(cfg.seed)
    np.random.seed(cfg.seed % 2**32)  # noqa: NPY002 -- we use own Generators; this is for others
    torch.manual_seed(cfg.seed)
    sampler = torch.Generator().manual_seed(cfg.seed + 1)
    mb_rng = np.random.default_rng([cfg.seed, 2])

    envs = make_vector_env(cfg.env_id, cfg.num_envs, cfg.seed, cfg.env_threads)
    try:
        obs_dim, act_dim = check_spaces(envs)
        arch = architecture(cfg, obs_dim, act_dim)
        agent = build_agent(cfg, obs_dim, act_dim)
        collector = RolloutCollector(envs, agent.actor, agent.critic, agent.normalizer, sampler)
        counters = {"global_step": 0, "updates": 0}
        recent: deque[float] = deque(maxlen=100)
        if payload is not None:
            if payload["architecture"] != arch:
                raise CheckpointError(f"{ckpt_path}: architecture differs from its own config")
            _restore(payload, agent, collector, sampler, mb_rng)
            counters = {k: int(payload["counters"][k]) for k in counters}
            recent.extend(payload.get("recent_returns", []))
            try:
                obs = set_env_state(envs, payload["env_state"])
            except EnvStateError as err:
                # The agent resumes as saved; only the episodes under way are lost.
                log(f"warning: the envs cannot resume their episodes ({err}); they start anew")
                collector.start_new_episodes(restart_env_episodes(envs, payload["env_state"]))
            else:
                if not np.array_equal(obs, collector.obs_raw):
                    log(
                        "warning: the env did not replay to the saved state (not deterministic?);"
                        " the resumed run will not match an uninterrupted one exactly"
                    )
                    collector.obs_raw = obs
        else:
            collector.reset()
        return _loop(
            cfg,
            run_dir,
            agent,
            collector,
            envs,
            sampler,
            mb_rng,
            counters,
            recent,
            arch,
            resumed=payload is not None,
            progress=progress,
            log=log,
            on_update=on_update,
        )
    finally:
        envs.close()


def _restore(
    payload: dict[str, Any],
    agent: Agent,
    collector: RolloutCollector,
    sampler: torch.Generator,
    mb_rng: np.random.Generator,
) -> None:
    load_module_state(agent.actor, payload["actor"], "actor")
    load_module_state(agent.critic, payload["critic"], "critic")
    agent.actor_opt.load_state_dict(payload["actor_opt"])
    agent.critic_opt.load_state_dict(payload["critic_opt"])
    if agent.icm is not None:
        load_module_state(agent.icm, payload["icm"], "curiosity module")
        agent.icm_opt.load_state_dict(payload["icm_opt"])
    agent.normalizer.load_state_dict(payload["normalizer"])
    collector.load_state_dict(payload["collector"])
    _set_rng_state(payload["rng"], sampler, mb_rng)


def _payload(
    cfg: Config,
    arch: dict[str, Any],
    agent: Agent,
    collector: RolloutCollector,
    sampler: torch.Generator,
    mb_rng: np.random.Generator,
    counters: dict[str, int],
    recent: deque[float],
) -> dict[str, Any]:
    from agents.checkpoint import FORMAT_VERSION

    env_state = get_env_state(collector.envs)
    return {
        "format_version": FORMAT_VERSION,
        "env_id": cfg.env_id,
        "algo": cfg.algo,
        "config": cfg.to_dict(),
        "architecture": arch,
        "actor": agent.actor.state_dict(),
        "critic": agent.critic.state_dict(),
        "actor_opt": agent.actor_opt.state_dict(),
        "critic_opt": agent.critic_opt.state_dict(),
        "icm": agent.icm.state_dict() if agent.icm is not None else None,
        "icm_opt": agent.icm_opt.state_dict() if agent.icm_opt is not None else None,
        "normalizer": agent.normalizer.state_dict(),
        "collector": collector.state_dict(),
        "env_state": env_state,
        "rng": _rng_state(sampler, mb_rng),
        "counters": {**counters, "episodes": collector.episodes},
        "recent_returns": list(recent),
    }


def _loop(
    cfg: Config,
    run_dir: Path,
    agent: Agent,
    collector: RolloutCollector,
    envs,
    sampler: torch.Generator,
    mb_rng: np.random.Generator,
    counters: dict[str, int],
    recent: deque[float],
    arch: dict[str, Any],
    *,
    resumed: bool,
    progress: bool,
    log: Callable[[str], None],
    on_update: Callable[[dict[str, Any]], None] | None = None,
) -> dict[str, Any]:
    from torch.utils.tensorboard import SummaryWriter  # slow import, only when training

    if resumed:  # forget what was logged after the checkpoint; it is about to be redone
        _truncate_csv(run_dir / "episodes.csv", "episode", collector.episodes)
        _truncate_csv(run_dir / "updates.csv", "update", counters["updates"])
    writer = SummaryWriter(str(run_dir), purge_step=counters["global_step"] if resumed else None)
    ep_file, ep_csv = _open_csv(run_dir / "episodes.csv", EPISODE_FIELDS)
    up_file, up_csv = _open_csv(run_dir / "updates.csv", UPDATE_FIELDS)

    buf = RolloutBuffer(cfg.num_steps, cfg.num_envs, *(arch["obs_dim"], arch["act_dim"]))
    total = cfg.num_updates * cfg.batch_size
    start_step = counters["global_step"]
    t0 = last_ckpt = time.monotonic()
    bar = tqdm(
        total=total,
        initial=start_step,
        unit="step",
        unit_scale=True,
        disable=not progress,
        dynamic_ncols=True,
        smoothing=0.1,
    )

    def checkpoint() -> None:
        save_checkpoint(
            run_dir / CHECKPOINT_NAME,
            _payload(cfg, arch, agent, collector, sampler, mb_rng, counters, recent),
        )

    try:
        while counters["updates"] < cfg.num_updates:
            # 1. Rollout: T vector steps with batched inference.
            episodes: list[Episode] = collector.collect(buf, counters["global_step"])
            counters["global_step"] += cfg.batch_size
            elapsed = time.monotonic() - t0
            for ep in episodes:
                recent.append(ep.ret)
                ep_csv.writerow(
                    {
                        "episode": ep.episode,
                        "global_step": ep.global_step,
                        "env_index": ep.env_index,
                        "return": f"{ep.ret:.6g}",
                        "length": ep.length,
                        "fallen": int(ep.fallen),
                        "terminated": int(ep.terminated),
                        "time_s": f"{elapsed:.2f}",
                    }
                )
                writer.add_scalar("charts/episodic_return", ep.ret, ep.global_step)
                writer.add_scalar("charts/episodic_length", ep.length, ep.global_step)

            # 2. Curiosity: intrinsic reward added to the env reward before GAE.
            rewards = buf.rewards
            intrinsic = 0.0
            if agent.icm is not None:
                r_i = (
                    agent.icm.intrinsic_reward(
                        buf.flat("obs"), buf.flat("actions").clamp(-1.0, 1.0), buf.flat("next_obs")
                    )
                    .numpy()
                    .reshape(rewards.shape)
                )
                intrinsic = float(r_i.mean())
                rewards = rewards + r_i

            # 3. GAE (truncation bootstraps from V(final obs), termination does not).
            adv, ret = compute_gae(
                rewards,
                buf.values,
                buf.next_values,
                buf.terminated,
                buf.truncated,
                cfg.gamma,
                cfg.gae_lambda,
            )

            # 4. K epochs of minibatch PPO updates.
            if cfg.anneal_lr:
                _set_learning_rates(cfg, agent, 1.0 - counters["updates"] / cfg.num_updates)
            batch = Batch(
                obs=buf.flat("obs"),
                actions=buf.flat("actions"),
                mu_old=buf.flat("mu"),
                log_std_old=buf.flat("log_std"),
                advantages=torch.from_numpy(adv.reshape(-1)),
                returns=torch.from_numpy(ret.reshape(-1)),
                next_obs=buf.flat("next_obs"),
            )
            stats = ppo_update(
                cfg,
                agent.actor,
                agent.critic,
                agent.actor_opt,
                agent.critic_opt,
                batch,
                mb_rng,
                agent.icm,
                agent.icm_opt,
            )
            counters["updates"] += 1

            # 5. Logging.
            elapsed = time.monotonic() - t0
            sps = (counters["global_step"] - start_step) / max(elapsed, 1e-9)
            row = {
                "update": counters["updates"],
                "global_step": counters["global_step"],
                "episodes": collector.episodes,
                "time_s": elapsed,
                "steps_per_second": sps,
                "value": float(buf.values.mean()),
                "value_target": float(ret.mean()),
                "advantage": float(adv.mean()),
                "explained_variance": explained_variance(buf.values, ret),
                "intrinsic_reward": intrinsic,
                "icm_forward_loss": float("nan"),
                "icm_inverse_loss": float("nan"),
                **stats,
            }
            up_csv.writerow(
                {
                    k: (f"{v:.6g}" if isinstance(v, float) else v)
                    for k, v in row.items()
                    if k in UPDATE_FIELDS
                }
            )
            step = counters["global_step"]
            for name in ("value", "value_target", "advantage"):
                writer.add_scalar(f"values/{name}", row[name], step)
            for name in (
                "policy_loss",
                "value_loss",
                "entropy",
                "approx_kl",
                "clip_fraction",
                "explained_variance",
            ):
                writer.add_scalar(f"losses/{name}", row[name], step)
            if agent.icm is not None:
                writer.add_scalar("icm/intrinsic_reward", intrinsic, step)
                for name in ("icm_forward_loss", "icm_inverse_loss"):
                    if name in stats:
                        writer.add_scalar(f"icm/{name[4:]}", stats[name], step)
            writer.add_scalar("charts/steps_per_second", sps, step)
            bar.update(cfg.batch_size)
            if recent:
                bar.set_postfix_str(
                    f"ret {np.mean(recent):.1f} ep {collector.episodes}", refresh=False
                )

            # 6. Periodic checkpoint, only here at an update boundary (exact resume).
            if time.monotonic() - last_ckpt >= cfg.checkpoint_every:
                ep_file.flush()
                up_file.flush()
                checkpoint()
                last_ckpt = time.monotonic()

            # 7. Optional hook (a sweep reports to Ray Tune, which may stop the run here).
            if on_update is not None:
                ep_file.flush()
                up_file.flush()
                writer.flush()
                mean = float(np.mean(recent)) if recent else float("nan")
                on_update({**row, "recent_mean_return": mean})
        checkpoint()
    finally:
        bar.close()
        ep_file.close()
        up_file.close()
        writer.close()
    elapsed = time.monotonic() - t0
    steps = counters["global_step"] - start_step
    summary = {
        "run_dir": str(run_dir),
        "global_step": counters["global_step"],
        "updates": counters["updates"],
        "episodes": collector.episodes,
        "train_seconds": elapsed,
        "steps_per_second": steps / max(elapsed, 1e-9),
        "recent_mean_return": float(np.mean(recent)) if recent else float("nan"),
    }
    log(
        f"trained {summary['global_step']} steps ({summary['episodes']} episodes) in "
        f"{elapsed:.1f} s, {summary['steps_per_second']:.0f} steps/s; recent mean return "
        f"{summary['recent_mean_return']:.1f}; checkpoint {run_dir / CHECKPOINT_NAME}"
    )
    return summary
