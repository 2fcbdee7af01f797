"""The training loop: collect -> (curiosity) -> GAE -> PPO update -> log -> (validate) -> save.

``Run`` is one training run in its folder: ``Run.start(cfg, run_dir)`` or
``Run.resume(run_dir)``, then ``run.step()`` once per update, ``run.save()`` for a checkpoint
(``run.state_dict()``). ``train`` drives a run to its end, as ``python -m agents train`` does.

Reproducibility and resume
--------------------------
Every source of randomness has its own seeded generator and is saved in checkpoints:
network init (torch global RNG, seeded once), action noise (a torch.Generator), minibatch
order (a numpy Generator), and the environments, whose episodes are seeded from
(seed, global episode number) by ``agents.vecenv``.  Checkpoints are taken only at update
boundaries (after an update, before the next rollout) and also store the exact env state (the
native vector env's own snapshot, or each env's episode number and the actions of its
unfinished episode, replayed on resume). So ``train --resume`` continues bit for bit as if the
run had never stopped: a resumed run ends with the same parameters as an uninterrupted one
(tested), with no extra env resets in either. Same seed + same machine + same
``torch_threads`` = same result.
"""

from __future__ import annotations

import json
import random
import time
from collections import deque
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tqdm import tqdm

from agents import threads
from agents.agent import Agent, architecture
from agents.checkpoint import (
    BEST_NAME,
    CHECKPOINT_NAME,
    FORMAT_VERSION,
    load_checkpoint,
    save_checkpoint,
)
from agents.config import Config
from agents.errors import CheckpointError, UsageError
from agents.gae import compute_gae
from agents.history import network_input_dim
from agents.ppo import explained_variance, ppo_update
from agents.reward_scale import RewardScaler
from agents.rollout import RolloutBuffer, RolloutCollector
from agents.run_log import EPISODE_FIELDS, UPDATE_FIELDS, VALIDATION_CSV, RunLog
from agents.threads import pick_threads, using_torch_threads
from agents.validation import Validation
from agents.vecenv import (
    check_spaces,
    get_env_state,
    make_vector_env,
    resume_env_episodes,
)

__all__ = ["EPISODE_FIELDS", "UPDATE_FIELDS", "Run", "resume", "train"]

RECENT_EPISODES = 100  # the window of the solved criterion, for the recent mean return


def global_rng_state() -> dict[str, Any]:
    """The global Python, numpy and torch generators' states (for ``set_global_rng_state``;
    numpy's key as a list, which a checkpoint holds without pickled arrays)."""
    np_state = np.random.get_state()  # noqa: NPY002 -- saved for third-party code using it
    return {
        "python": random.getstate(),
        "numpy": (np_state[0], np_state[1].tolist(), *np_state[2:]),
        "torch": torch.get_rng_state(),
    }


def set_global_rng_state(state: dict[str, Any]) -> None:
    """Put the global generators back where ``global_rng_state`` found them."""
    with restoring_rng():
        random.setstate(state["python"])
        name, key, *rest = state["numpy"]
        np.random.set_state((name, np.asarray(key, np.uint32), *rest))  # noqa: NPY002
        torch.set_rng_state(state["torch"])


@contextmanager
def restoring_rng() -> Iterator[None]:
    """Setting generators from a checkpoint's ``rng``: whatever its bytes held, a
    CheckpointError saying so rather than the generator's own error."""
    try:
        yield
    except Exception as err:  # noqa: BLE001 (each generator raises its own kinds)
        raise CheckpointError(
            f"the checkpoint's rng does not restore the generators ({type(err).__name__}: {err})"
        ) from None


class Randomness:
    """The run's generators, seeded from ``seed``: action noise, minibatch order, and the
    global Python, numpy and torch generators (network init, and any third-party code)."""

    def __init__(self, seed: int) -> None:
        random.seed(seed)
        np.random.seed(seed % 2**32)  # noqa: NPY002 -- we use own Generators; this is for others
        torch.manual_seed(seed)
        self.sampler = torch.Generator().manual_seed(seed + 1)
        self.minibatch = np.random.default_rng([seed, 2])

    def state_dict(self) -> dict[str, Any]:
        return {
            **global_rng_state(),
            "sampler": self.sampler.get_state(),
            "minibatch": self.minibatch.bit_generator.state,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        set_global_rng_state(state)
        with restoring_rng():
            self.sampler.set_state(state["sampler"])
            self.minibatch.bit_generator.state = state["minibatch"]


def new_run_dir(run_dir: str | Path, log: Callable[[str], None]) -> Path:
    """``run_dir`` made ready for a new run: UsageError if it already holds one; what a run
    killed before its first checkpoint left there (its walker, its validations) is removed."""
    run_dir = Path(run_dir)
    if (run_dir / CHECKPOINT_NAME).exists():
        raise UsageError(
            f"{run_dir} already holds a run; use --resume {run_dir} to continue "
            "it, or choose another --out"
        )
    run_dir.mkdir(parents=True, exist_ok=True)
    for stale in (BEST_NAME, VALIDATION_CSV):
        if (run_dir / stale).exists():
            log(f"removing {run_dir / stale}, left by a run that never saved a checkpoint")
            (run_dir / stale).unlink()
    return run_dir


def saved_run(run_dir: str | Path, total_steps: int | None) -> tuple[dict[str, Any], Config]:
    """The latest checkpoint of the run in ``run_dir`` (not its best.pt) and its config, with
    ``total_steps`` where given (to extend it); CheckpointError where there is none."""
    latest = Path(run_dir) / CHECKPOINT_NAME
    if not latest.exists():
        raise CheckpointError(f"no {CHECKPOINT_NAME} in run directory {run_dir}")
    payload = load_checkpoint(latest)
    cfg = Config.from_dict(payload["config"])
    return payload, cfg if total_steps is None else cfg.replace(total_steps=total_steps)


def prepare_run(cfg: Config, run_dir: Path, log: Callable[[str], None]) -> int:
    """What every run (new or resumed, either learner) does first: write its ``config.json``
    and take its threads, said in its first line; returns the env's threads."""
    (run_dir / "config.json").write_text(json.dumps(cfg.to_dict(), indent=2) + "\n")
    env_threads, torch_threads, picked = pick_threads(
        cfg.env_threads, cfg.torch_threads, cfg.num_envs
    )
    log(picked)
    torch.set_num_threads(torch_threads)  # on purpose: see Config.torch_threads
    return env_threads


class Run:
    """One training run: its config, envs, agent, generators and counters, in ``run_dir``.

    Make one with ``Run.start`` (a new folder) or ``Run.resume`` (a saved one), not with the
    constructor, which leaves the episodes and logs unopened; close it (or use it as a context
    manager) to release its envs and logs.
    """

    def __init__(self, cfg: Config, run_dir: str | Path, log: Callable[[str], None] = print):
        self.cfg, self.run_dir, self._say = cfg.validate(), Path(run_dir), log
        env_threads = prepare_run(cfg, self.run_dir, log)
        self.rng = Randomness(cfg.seed)
        self._log: RunLog | None = None
        self.envs = make_vector_env(cfg.env_id, cfg.num_envs, cfg.seed, env_threads, cfg.env_kwargs)
        try:
            self._build()
        except Exception:
            self.envs.close()
            raise

    def _build(self) -> None:
        cfg = self.cfg
        obs_dim, act_dim = check_spaces(self.envs)
        self.architecture = architecture(cfg, obs_dim, act_dim)
        self.agent = Agent.build(cfg, obs_dim, act_dim)
        a = self.agent
        self.collector = RolloutCollector(
            self.envs, a.actor, a.critic, a.normalizer, self.rng.sampler, cfg.obs_history
        )
        input_dim = network_input_dim(obs_dim, cfg.obs_history)
        self.buffer = RolloutBuffer(cfg.num_steps, cfg.num_envs, input_dim, act_dim)
        self.reward_scaler: RewardScaler | None = None
        if cfg.normalize_rewards:
            self.reward_scaler = RewardScaler(cfg.num_envs, cfg.gamma, cfg.reward_clip)
        self.validation = Validation(cfg) if cfg.validate_every else None
        self.global_step = self.updates = 0
        self.recent: deque[float] = deque(maxlen=RECENT_EPISODES)
        self._clock = self._last_save = time.monotonic()
        self._start_step = 0
        self.validation_seconds = 0.0  # this session's, left out of its clock

    @classmethod
    def start(cls, cfg: Config, run_dir: str | Path, log: Callable[[str], None] = print) -> Run:
        """A new run in ``run_dir`` (UsageError if it already holds one)."""
        run_dir = new_run_dir(run_dir, log)
        run = cls(cfg.validate(), run_dir, log)
        try:
            if cfg.init_from is not None:
                run.agent.start_from(load_checkpoint(cfg.init_from), run.architecture)
            run.collector.reset()
            run._open_log(resumed=False)
        except Exception:
            run.close()
            raise
        return run

    @classmethod
    def resume(
        cls,
        run_dir: str | Path,
        total_steps: int | None = None,
        log: Callable[[str], None] = print,
        *,
        saved: tuple[dict[str, Any], Config] | None = None,
    ) -> Run:
        """The run saved in ``run_dir``, from its last checkpoint; ``total_steps`` extends it.
        ``saved``: that checkpoint and config as ``saved_run`` read them already."""
        payload, cfg = saved if saved is not None else saved_run(run_dir, total_steps)
        run = cls(cfg, run_dir, log)
        try:
            run.load_state_dict(payload)
            run._open_log(resumed=True)
        except Exception:
            run.close()
            raise
        return run

    # -- one update ----------------------------------------------------------------------------

    @property
    def done(self) -> bool:
        return self.updates >= self.cfg.num_updates

    @property
    def recent_mean_return(self) -> float:
        """Mean return of the last 100 episodes (NaN before the first)."""
        return float(np.mean(self.recent)) if self.recent else float("nan")

    def step(self) -> dict[str, Any]:
        """One update: rollout, reward scaling, curiosity, advantages, PPO epochs, logs; returns
        its log row."""
        if self.done:  # past the planned updates an annealed learning rate would turn negative
            raise RuntimeError(
                f"the run has done its {self.cfg.num_updates} updates; resume it with a larger "
                "total_steps to train on"
            )
        cfg, agent, buf = self.cfg, self.agent, self.buffer
        # 1. Rollout: T vector steps with batched inference (on one torch thread: see
        # threads.INFERENCE_TORCH_THREADS).
        with using_torch_threads(threads.INFERENCE_TORCH_THREADS):
            episodes = self.collector.collect(buf, self.global_step)
        self.global_step += cfg.batch_size
        self.recent.extend(ep.ret for ep in episodes)
        self._log.episodes(episodes, time.monotonic() - self._clock)
        # 2. The learner's rewards: the env's, with its own fall reward if asked, scaled if
        # asked, plus curiosity's intrinsic reward (in its own units, after the scaling).
        rewards, intrinsic = buf.rewards, 0.0
        if cfg.fall_reward is not None:
            rewards = np.where(buf.fallen, np.float32(cfg.fall_reward), rewards)
        if self.reward_scaler is not None:
            rewards = self.reward_scaler.scale(rewards, buf.terminated | buf.truncated)
        if agent.icm is not None:
            obs, actions, next_obs = buf.flat("obs"), buf.flat("actions"), buf.flat("next_obs")
            r_i = agent.icm.intrinsic_reward(obs, actions.clamp(-1.0, 1.0), next_obs)
            r_i = r_i.numpy().reshape(rewards.shape)
            intrinsic, rewards = float(r_i.mean()), rewards + r_i
        # 3. GAE (truncation bootstraps from V(final obs), termination does not).
        adv, ret = compute_gae(
            rewards, buf.values, buf.next_values, buf.terminated, buf.truncated,
            cfg.gamma, cfg.gae_lambda,
        )  # fmt: skip
        # 4. K epochs of minibatch PPO updates.
        if cfg.anneal_lr:
            agent.set_learning_rates(cfg, cfg.lr_fraction(self.updates))
        stats = ppo_update(
            cfg, agent.actor, agent.critic, agent.actor_opt, agent.critic_opt,
            buf.batch(adv, ret), self.rng.minibatch, agent.icm, agent.icm_opt,
        )  # fmt: skip
        self.updates += 1
        # 5. Logging.
        elapsed = time.monotonic() - self._clock
        row = {
            "update": self.updates,
            "global_step": self.global_step,
            "episodes": self.collector.episodes,
            "time_s": elapsed,
            "steps_per_second": (self.global_step - self._start_step) / max(elapsed, 1e-9),
            "value": float(buf.values.mean()),
            "value_target": float(ret.mean()),
            "advantage": float(adv.mean()),
            "explained_variance": explained_variance(buf.values, ret),
            "intrinsic_reward": intrinsic,
            "icm_forward_loss": float("nan"),
            "icm_inverse_loss": float("nan"),
            **stats,
        }
        self._log.update(row, curiosity=agent.icm is not None)
        return row

    # -- checkpoints ---------------------------------------------------------------------------

    def validation_due(self) -> bool:
        """Whether the walker is due to play its validation episodes now (``validate_every``)."""
        return self.validation is not None and self.validation.due(self.global_step, self.done)

    def validate(self) -> dict[str, Any]:
        """Play the walker's validation episodes, log them, and keep it as ``best.pt`` if it is
        the best so far; returns the ``validation.csv`` row."""
        assert self.validation is not None, "the run does not validate (validate_every = 0)"
        row = self.validation.validate(
            self.agent.actor,
            self.agent.normalizer,
            update=self.updates,
            global_step=self.global_step,
            train_seconds=time.monotonic() - self._clock,
        )
        self._clock += row["seconds"]  # the run's clock (time_s) counts training, as solve_time's
        self.validation_seconds += row["seconds"]
        self._log.validation(row)
        if row["best"]:
            save_checkpoint(self.run_dir / BEST_NAME, self.state_dict())
            # And the run's checkpoint with it: a resume then starts from this walker's state,
            # never from an earlier one that could train another way past a best.pt on disk.
            self.save()
        return row

    def checkpoint_due(self) -> bool:
        """Whether ``checkpoint_every`` seconds have passed since the last save."""
        return time.monotonic() - self._last_save >= self.cfg.checkpoint_every

    def save(self) -> None:
        """A checkpoint of the run now (call it between updates: resume is exact there)."""
        self._log.flush()
        save_checkpoint(self.run_dir / CHECKPOINT_NAME, self.state_dict())
        self._last_save = time.monotonic()

    def state_dict(self) -> dict[str, Any]:
        cfg = self.cfg
        return {
            "format_version": FORMAT_VERSION,
            "env_id": cfg.env_id,
            "algo": cfg.algo,
            "config": cfg.to_dict(),
            "architecture": self.architecture,
            **self.agent.state_dict(),
            "collector": self.collector.state_dict(),
            "env_state": get_env_state(self.envs),
            "rng": self.rng.state_dict(),
            "counters": {
                "global_step": self.global_step,
                "updates": self.updates,
                "episodes": self.collector.episodes,
            },
            "recent_returns": list(self.recent),
            **({"validation": self.validation.state_dict()} if self.validation else {}),
            **({"reward_scaler": self.reward_scaler.state_dict()} if self.reward_scaler else {}),
        }

    def load_state_dict(self, payload: dict[str, Any]) -> None:
        if payload["architecture"] != self.architecture:
            where = self.run_dir / CHECKPOINT_NAME
            raise CheckpointError(f"{where}: architecture differs from its own config")
        self.agent.load_state_dict(payload)
        self.collector.load_state_dict(payload["collector"])
        self.rng.load_state_dict(payload["rng"])
        self.global_step = int(payload["counters"]["global_step"])
        self.updates = int(payload["counters"]["updates"])
        self._start_step = self.global_step
        self.recent.extend(payload.get("recent_returns", []))
        if self.validation is not None and "validation" in payload:
            self.validation.load_state_dict(payload["validation"])
        if self.reward_scaler is not None and "reward_scaler" in payload:
            self.reward_scaler.load_state_dict(payload["reward_scaler"])
        states, latest = payload["env_state"], self.collector.obs_raw
        obs, anew = resume_env_episodes(self.envs, states, latest, self._say)
        if not anew:
            self.collector.replace_latest(obs)  # the envs' own, where a replay fell short
            return
        self.collector.start_new_episodes(obs)
        if self.reward_scaler is not None:
            self.reward_scaler.returns[:] = 0.0  # the episodes they belonged to are gone

    # -- the rest ------------------------------------------------------------------------------

    def _open_log(self, resumed: bool) -> None:
        at = (self.collector.episodes, self.global_step) if resumed else None
        self._log = RunLog(self.run_dir, resumed_at=at)
        self._clock = self._last_save = time.monotonic()

    def flush_logs(self) -> None:
        """Logs on disk (TensorBoard's too), for whoever reads them during the run."""
        self._log.flush(tensorboard=True)

    def summary(self) -> dict[str, Any]:
        elapsed = time.monotonic() - self._clock
        return {
            "run_dir": str(self.run_dir),
            "global_step": self.global_step,
            "updates": self.updates,
            "episodes": self.collector.episodes,
            "train_seconds": elapsed,
            "steps_per_second": (self.global_step - self._start_step) / max(elapsed, 1e-9),
            "recent_mean_return": self.recent_mean_return,
            **(
                {
                    "best_validation": self.validation.best,
                    "best_step": self.validation.best_step,
                    "validation_seconds": self.validation_seconds,
                }
                if self.validation
                else {}
            ),
        }

    def close(self) -> None:
        if self._log is not None:
            self._log.close()
        self.envs.close()

    def __enter__(self) -> Run:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def train(
    cfg: Config,
    run_dir: str | Path,
    *,
    resume: bool = False,
    progress: bool = True,
    log: Callable[[str], None] = print,
    on_update: Callable[[dict[str, Any]], None] | None = None,
) -> dict[str, Any]:
    """Train (or, with ``resume``, continue) the run in ``run_dir`` to its end; its summary.

    On resume ``cfg`` is ignored except for ``total_steps`` (to extend a run); everything
    else comes from the checkpoint.  ``on_update``, if given, is called after every update
    (logs flushed) with that update's ``updates.csv`` row plus ``recent_mean_return`` (mean
    return of the last 100 episodes, NaN before the first); ``agents.sweep`` reports it to
    Ray Tune, which may stop the run there.
    """
    if resume:
        return _continue(run_dir, cfg.total_steps, progress, log, on_update)
    if cfg.algo == "tqc":
        return _train_tqc(cfg, run_dir, log=log, on_update=on_update)
    return _drive(Run.start(cfg, run_dir, log=log), progress, log, on_update)


def resume(
    run_dir: str | Path,
    total_steps: int | None = None,
    *,
    progress: bool = True,
    log: Callable[[str], None] = print,
    on_update: Callable[[dict[str, Any]], None] | None = None,
) -> dict[str, Any]:
    """Continue the run saved in ``run_dir`` to its end, or to ``total_steps`` env steps."""
    return _continue(run_dir, total_steps, progress, log, on_update)


def _continue(
    run_dir: str | Path,
    total_steps: int | None,
    progress: bool,
    log: Callable[[str], None],
    on_update: Callable[[dict[str, Any]], None] | None,
) -> dict[str, Any]:
    saved = saved_run(run_dir, total_steps)  # read once, for the learner and its state
    payload, cfg = saved
    if payload["algo"] == "tqc":  # its state is SB3's, beside the checkpoint (agents.tqc)
        return _train_tqc(cfg, run_dir, saved=saved, log=log, on_update=on_update)
    return _drive(Run.resume(run_dir, log=log, saved=saved), progress, log, on_update)


def summary_line(summary: dict[str, Any]) -> str:
    """What a finished training session says of itself (``Run.summary`` or ``TQCRun``'s)."""
    return (
        f"trained {summary['global_step']} steps ({summary['episodes']} episodes) in "
        f"{summary['train_seconds']:.1f} s, {summary['steps_per_second']:.0f} steps/s; recent "
        f"mean return {summary['recent_mean_return']:.1f}; checkpoint "
        f"{Path(summary['run_dir']) / CHECKPOINT_NAME}"
    )


def _train_tqc(cfg: Config, run_dir: str | Path, **kwargs: Any) -> dict[str, Any]:
    """A TQC run (``agents.tqc``; imported here: it needs the ``zoo`` extra). It reports no
    updates to a sweep: SB3's loop has none of PPO's."""
    if kwargs.pop("on_update") is not None:
        raise UsageError("algo tqc cannot report to a sweep (on_update): it has no PPO updates")
    try:
        from agents.tqc import train_tqc
    except ModuleNotFoundError as err:  # an extra: say how to get it (only for its own modules)
        if err.name not in ("sb3_contrib", "stable_baselines3"):
            raise
        raise UsageError(
            'algo tqc needs sb3-contrib: pip install -e ".[zoo]" (or pip install sb3-contrib)'
        ) from None
    return train_tqc(cfg, run_dir, **kwargs)


def _drive(
    run: Run,
    progress: bool,
    log: Callable[[str], None],
    on_update: Callable[[dict[str, Any]], None] | None,
) -> dict[str, Any]:
    """Step ``run`` to its end with a progress bar, checkpoints and the ``on_update`` hook."""
    with run:
        total = run.cfg.num_updates * run.cfg.batch_size
        bar = tqdm(
            total=total, initial=run.global_step, unit="step", unit_scale=True,
            disable=not progress, dynamic_ncols=True, smoothing=0.1,
        )  # fmt: skip
        try:
            while not run.done:
                row = run.step()
                bar.update(run.cfg.batch_size)
                if run.recent:
                    note = f"ret {run.recent_mean_return:.1f} ep {run.collector.episodes}"
                    bar.set_postfix_str(note, refresh=False)
                if run.validation_due():
                    v = run.validate()
                    if progress:
                        best = " (the best so far)" if v["best"] else ""
                        bar.write(f"{run.global_step} steps: validation {v['average']:.1f}{best}")
                if run.checkpoint_due():  # only here, at an update boundary: exact resume
                    run.save()
                if on_update is not None:
                    run.flush_logs()
                    on_update({**row, "recent_mean_return": run.recent_mean_return})
            run.save()
        finally:
            bar.close()
        summary = run.summary()
    log(summary_line(summary))
    if "best_validation" in summary:
        log(
            f"its walker: {run.run_dir / BEST_NAME}, validation average "
            f"{summary['best_validation']:.1f} at {summary['best_step']} steps (validation.csv; "
            f"{summary['validation_seconds']:.0f} s of validation, not in the time above)"
        )
    return summary
