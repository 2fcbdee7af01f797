"""TQC, the off-policy learner (``--algo tqc``): sb3-contrib's Truncated Quantile Critics on
the native vector env, with this package's fall shaping, memory, validation and checkpoints.

RL Zoo's best hardcore walker is a TQC (235 after 2M steps; ``docs/hardcore/README.md``), and
sb3-contrib's is a well-kept implementation, so the learning is theirs and this module is the
run around it:

* ``LearnerView`` is what the learner sees of the envs: the stack of the latest
  ``obs_history`` observations (``agents.history``, reset at each episode's start) and the
  training reward, ``fall_reward`` in place of a fall's -100. It logs every finished episode
  with the env's own return, so ``episodes.csv`` holds Box2D's scores as a PPO run's does.
* Every ``validate_every`` steps the actor's mean plays the validation episodes; the best is
  kept as ``best.pt``.
* Every ``checkpoint_every`` seconds the run saves its model (networks, optimizers, entropy
  coefficient) and its replay buffer in a new ``tqc-state-STEPS`` folder, then names that
  folder in ``checkpoint.pt`` (written atomically) with the envs' episodes and the generators'
  states. Saves fall between SB3's steps (after a step's gradient steps, before the next
  action), so a run killed at any moment resumes from the last complete state (``--resume``)
  and goes on as the uninterrupted run would have, bit for bit with the same torch threads
  (tested).
* The walker files (``checkpoint.pt``, ``best.pt``) are in the agents' format: the SB3 actor's
  mean, tanh(mu(s)), is exactly ``agents.networks.Actor``, so a TQC walker evaluates, records
  and ships by name without SB3 installed. It plays deterministically only (its exploration
  noise depends on the state, which ``agents.evaluate.Policy`` does not model).
"""

from __future__ import annotations

import os
import shutil
import time
from collections import deque
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch

# The zoo extra: agents.train imports this module only for a TQC run, and says how to get it.
from sb3_contrib import TQC
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecEnvWrapper

from agents.agent import architecture
from agents.checkpoint import (
    BEST_NAME,
    CHECKPOINT_NAME,
    FORMAT_VERSION,
    load_checkpoint,
    save_checkpoint,
)
from agents.config import Config
from agents.errors import CheckpointError
from agents.history import ObservationHistory, flat
from agents.networks import Actor
from agents.normalizer import IdentityNormalizer
from agents.rollout import Episode
from agents.run_log import UPDATE_FIELDS, RunLog
from agents.tqc_actor import agents_actor, tqc_parts, warm_start
from agents.tqc_anchor import Anchor, restored_walker
from agents.train import (
    RECENT_EPISODES,
    global_rng_state,
    new_run_dir,
    prepare_run,
    restoring_rng,
    saved_run,
    set_global_rng_state,
    summary_line,
)
from agents.validation import Validation
from agents.vecenv import (
    check_spaces,
    fell_by_reward,
    get_env_state,
    make_vector_env,
    resume_env_episodes,
)
from bipedal_mj.sb3 import PlanarBipedVecEnv

# A saved model and replay buffer: STATE_PREFIX + env steps + "-" + gradient steps.
STATE_PREFIX = "tqc-state-"
MODEL_FILE, BUFFER_FILE = "model.zip", "replay_buffer.pkl"
LOG_EVERY = 10_000  # env steps between updates.csv rows
PROBE_STATES = 1024  # replay-buffer states an updates.csv row measures the policy and critics on


class LearnerView(VecEnvWrapper):
    """The envs as the learner sees them: stacked observations and the shaped reward; and the
    run's record of each finished episode (in ``finished`` until the run logs them)."""

    def __init__(self, venv: PlanarBipedVecEnv, obs_history: int, fall_reward: float | None):
        low, high = venv.observation_space.low, venv.observation_space.high
        space = gym.spaces.Box(np.tile(low, obs_history), np.tile(high, obs_history))
        super().__init__(venv, observation_space=space)
        self.history = ObservationHistory(obs_history, venv.num_envs, low.shape[0])
        self.fall_reward = fall_reward
        self.returns = np.zeros(venv.num_envs)  # the env's rewards, as scored
        self.lengths = np.zeros(venv.num_envs, np.int64)
        self.global_step = self.episodes = 0
        self.finished: list[Episode] = []

    def reset(self) -> np.ndarray:
        self.start_anew(self.venv.reset())
        return self.stacked

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        obs, reward, dones, infos = self.venv.step_wait()
        self.history.push(obs)
        self.returns += reward
        self.lengths += 1
        self.global_step += self.num_envs
        shaped = reward.copy()
        ended = np.flatnonzero(dones)
        for i in ended:
            info = infos[i]
            terminated = not info.get("TimeLimit.truncated", False)
            fallen = bool(info.get("fallen", fell_by_reward(float(reward[i]), terminated)))
            if fallen and self.fall_reward is not None:
                shaped[i] = self.fall_reward
            # The finished episode's last stack (SB3 bootstraps a time limit's from it); the
            # row then starts its next episode.
            last = self.history.with_last(info["terminal_observation"][None], np.array([i]))
            info["terminal_observation"] = flat(last)[0]
            self.episodes += 1  # numbered from 1, as a PPO run's (RunLog truncates by them)
            self.finished.append(
                Episode(
                    episode=self.episodes,
                    global_step=self.global_step,
                    env_index=int(i),
                    ret=float(self.returns[i]),
                    length=int(self.lengths[i]),
                    fallen=fallen,
                    terminated=terminated,
                )
            )
            self.returns[i], self.lengths[i] = 0.0, 0
        self.history.restart(obs[ended], ended)
        return self.stacked, shaped, dones, infos

    def seed(self, seed: int | None = None) -> list[None]:
        """Nothing: each episode's seed comes from the run's seed and the episode's number
        (``agents.vecenv``), as in a PPO run; SB3's seed per env would replace them."""
        return [None] * self.num_envs

    def start_anew(self, obs: np.ndarray) -> None:
        """New episodes in every env, at their first observations ``obs``."""
        self.history.restart(obs)
        self.returns[:], self.lengths[:] = 0.0, 0

    @property
    def stacked(self) -> np.ndarray:
        """The current observations as the learner takes them."""
        return flat(self.history.frames).copy()

    def state_dict(self) -> dict[str, Any]:
        return {
            "frames": torch.from_numpy(self.history.frames.copy()),
            "returns": torch.from_numpy(self.returns.copy()),
            "lengths": torch.from_numpy(self.lengths.copy()),
            "global_step": self.global_step,
            "episodes": self.episodes,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """A ``state_dict`` (``load_checkpoint`` checked its kinds and shapes)."""
        self.history.load(state["frames"].numpy())
        self.returns = state["returns"].numpy().astype(np.float64).copy()
        self.lengths = state["lengths"].numpy().astype(np.int64).copy()
        self.global_step, self.episodes = int(state["global_step"]), int(state["episodes"])


class LearningRate:
    """The learning rate for SB3's progress (1 at the start, 0 at ``total_steps``): constant,
    or with ``anneal_lr`` linear from ``actor_lr`` to ``lr_end`` of it over ``anneal_steps``
    (0: ``total_steps``), as a PPO run's rates."""

    def __init__(self, cfg: Config) -> None:
        self.lr, self.anneal, self.end = cfg.actor_lr, cfg.anneal_lr, cfg.lr_end
        self.total, self.planned = cfg.total_steps, cfg.anneal_steps or cfg.total_steps

    def __call__(self, progress_remaining: float) -> float:
        if not self.anneal:
            return self.lr
        step = (1.0 - progress_remaining) * self.total
        return self.lr * (self.end + (1.0 - self.end) * (1.0 - min(1.0, step / self.planned)))


class WarmStartTQC(TQC):
    """sb3-contrib's TQC whose actor and entropy coefficient keep still for its first
    ``actor_frozen_steps`` gradient steps (``Config.actor_frozen_steps``): their optimizers'
    learning rates are 0 then, which makes Adam's steps exactly 0."""

    actor_frozen_steps = 0

    def _update_learning_rate(self, optimizers: Any) -> None:
        super()._update_learning_rate(optimizers)
        if self._n_updates < self.actor_frozen_steps:
            for optimizer in filter(None, (self.actor.optimizer, self.ent_coef_optimizer)):
                for group in optimizer.param_groups:
                    group["lr"] = 0.0


class TQCRun:
    """One TQC run in ``run_dir``: ``TQCRun.start`` (a new folder) or ``TQCRun.resume``."""

    def __init__(self, cfg: Config, run_dir: Path, log: Callable[[str], None]) -> None:
        self.cfg, self.run_dir, self._say = cfg.validate(), run_dir, log
        env_threads = prepare_run(cfg, run_dir, log)
        self.envs = make_vector_env(cfg.env_id, cfg.num_envs, cfg.seed, env_threads, cfg.env_kwargs)
        try:
            self.obs_dim, self.act_dim = check_spaces(self.envs)
            self.architecture = architecture(cfg, self.obs_dim, self.act_dim)
            self.view = LearnerView(PlanarBipedVecEnv(self.envs), cfg.obs_history, cfg.fall_reward)
            self.validation = Validation(cfg) if cfg.validate_every else None
        except Exception:
            self.envs.close()
            raise
        self.recent: deque[float] = deque(maxlen=RECENT_EPISODES)
        self.model: TQC | None = None
        self.anchor: Anchor | None = None
        self._log: RunLog | None = None
        self._clock = self._last_save = time.monotonic()
        self._start_step = 0
        self._saved_at = (-1, -1)  # env and gradient steps of the state checkpoint.pt names
        self._next_log = LOG_EVERY

    @classmethod
    def start(cls, cfg: Config, run_dir: str | Path, log: Callable[[str], None] = print) -> TQCRun:
        run = cls(cfg, new_run_dir(run_dir, log), log)
        try:
            run.model = WarmStartTQC(
                "MlpPolicy", run.view, learning_rate=LearningRate(cfg),
                buffer_size=cfg.buffer_size, learning_starts=cfg.learning_starts,
                batch_size=cfg.minibatch_size, tau=cfg.tau, gamma=cfg.gamma, train_freq=1,
                gradient_steps=cfg.gradient_steps,
                top_quantiles_to_drop_per_net=cfg.top_quantiles_to_drop,
                policy_kwargs={"net_arch": {"pi": list(cfg.actor_hidden),
                                            "qf": list(cfg.critic_hidden)}},
                ent_coef=f"auto_{cfg.ent_coef_init}", seed=cfg.seed, device="cpu",
            )  # fmt: skip
            run.model.actor_frozen_steps = cfg.actor_frozen_steps
            if cfg.init_from is not None:
                warm_start(run.model, load_checkpoint(cfg.init_from), cfg)
            if cfg.anchor_coef:
                run._anchor_to(run.walker_actor())
            run.model._last_obs = run.view.reset()  # noqa: SLF001 (SB3 starts from it)
            run._log = RunLog(run.run_dir)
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
    ) -> TQCRun:
        """The run saved in ``run_dir``, from its last state; ``total_steps`` extends it.
        ``saved``: its checkpoint and config as ``agents.train.saved_run`` read them already."""
        run_dir = Path(run_dir)
        payload, cfg = saved if saved is not None else saved_run(run_dir, total_steps)
        state_dir = _state_dir(run_dir, payload)
        run = cls(cfg, run_dir, log)
        try:
            run.model = _load_model(state_dir, run.view, LearningRate(cfg))
            run.model.actor_frozen_steps = cfg.actor_frozen_steps
            if cfg.anchor_coef:
                if "anchor" not in payload:
                    raise CheckpointError(f"{run_dir / CHECKPOINT_NAME} holds no anchor")
                input_dim = run.view.observation_space.shape[0]
                hidden = tuple(cfg.actor_hidden)
                walker = restored_walker(payload["anchor"], input_dim, run.act_dim, hidden)
                run._anchor_to(walker)
            run.view.load_state_dict(payload["view"])
            # SB3's load seeded every generator with the run's seed: back to where they were.
            if "rng" in payload:
                set_global_rng_state(payload["rng"])
                with restoring_rng():
                    generator = run.model.action_space.np_random.bit_generator
                    generator.state = payload["rng"]["actions"]
            else:  # written before checkpoints held them (and after a step's transition, short
                # of its gradient steps): at least not the first session's draws again
                run.model.set_random_seed(cfg.seed + run.view.global_step)
            latest = run.view.history.frames[:, -1]
            obs, anew = resume_env_episodes(run.envs, payload["env_state"], latest, log)
            if anew:
                run.view.start_anew(obs)
            else:
                latest[:] = obs  # the envs' own, where a replay did not reach the saved ones
            run.model._last_obs = run.view.stacked  # noqa: SLF001
            run.recent.extend(payload.get("recent_returns", []))
            if run.validation is not None and "validation" in payload:
                run.validation.load_state_dict(payload["validation"])
            run._log = RunLog(run_dir, resumed_at=(run.view.episodes, run.view.global_step))
            run._start_step = run.view.global_step
            run._saved_at = (run.view.global_step, run.model._n_updates)  # noqa: SLF001
            run._next_log = (run.view.global_step // LOG_EVERY + 1) * LOG_EVERY
        except Exception:
            run.close()
            raise
        return run

    # -- the learning, through SB3's loop ------------------------------------------------------

    def learn(self) -> dict[str, Any]:
        """Train to ``total_steps``, with validations and checkpoints; the run's summary."""
        remaining = self.cfg.total_steps - self.model.num_timesteps
        if remaining > 0:
            self.model.learn(
                remaining, callback=_Hook(self), log_interval=None, reset_num_timesteps=False
            )
        # The last step's logs: SB3 calls back before a step, not after.
        self._log_finished()
        if self.view.global_step >= self._next_log:
            self._log_update()
        if self.validation is not None and self.validation.due(self.view.global_step, True):
            self.validate()
        self.save()
        return self.summary()

    def between_steps(self) -> None:
        """SB3's callback before each vector step (after the last one's transition and
        gradient steps, if any): logs, validation and checkpoint when due."""
        self._log_finished()
        if self.view.global_step >= self._next_log:
            self._log_update()
        if self.validation is not None and self.validation.due(self.view.global_step, False):
            self.validate()
        if time.monotonic() - self._last_save >= self.cfg.checkpoint_every:
            self.save()

    def _log_finished(self) -> None:
        """Log the episodes the last step finished and count them in ``recent``."""
        self._log.episodes(self.view.finished, time.monotonic() - self._clock)
        self.recent.extend(ep.ret for ep in self.view.finished)
        self.view.finished.clear()

    def _log_update(self) -> None:
        self._next_log += LOG_EVERY
        if self.model._n_updates == 0:  # noqa: SLF001 (no gradient step yet: no row to log)
            return
        values = self.model.logger.name_to_value  # SB3 keeps the last train() values there
        elapsed = time.monotonic() - self._clock
        nan = float("nan")
        row = dict.fromkeys(UPDATE_FIELDS, nan) | {  # PPO's columns stay empty
            "update": self.model._n_updates,  # noqa: SLF001 (gradient steps so far)
            "global_step": self.view.global_step,
            "episodes": self.view.episodes,
            "time_s": elapsed,
            "steps_per_second": (self.view.global_step - self._start_step) / max(elapsed, 1e-9),
            "policy_loss": float(values.get("train/actor_loss", nan)),
            "value_loss": float(values.get("train/critic_loss", nan)),
            "intrinsic_reward": 0.0,
            **self._probe(states := self._probe_states()),
        }
        self._log.update(row, curiosity=False)
        self._log.flush()  # for whoever reads the logs between the (rare) checkpoints
        if self.anchor is not None:
            weight = self.anchor.weight(self.model._n_updates)  # noqa: SLF001
            self._say(
                f"{self.view.global_step} steps: anchor weight {weight:.3g}, "
                f"mean squared distance to the walker {self.anchor.distance(states):.4f}"
            )

    def _probe_states(self) -> torch.Tensor:
        """``PROBE_STATES`` states of the replay buffer, drawn from a generator of their own
        (the run's do not move)."""
        buffer = self.model.replay_buffer
        rows = buffer.buffer_size if buffer.full else buffer.pos
        picks = np.random.default_rng(self.view.global_step).integers(
            (rows, buffer.n_envs), size=(PROBE_STATES, 2)
        )
        return torch.as_tensor(buffer.observations[picks[:, 0], picks[:, 1]])

    def _probe(self, states: torch.Tensor) -> dict[str, float]:
        """The policy's entropy (the squashed Gaussian's, estimated from its log-likelihood of
        its own actions) and the critics' value (all their quantiles' mean) at ``states``."""
        with torch.no_grad(), torch.random.fork_rng(devices=[]):
            actions, log_prob = self.model.actor.action_log_prob(states)
            quantiles = self.model.critic(states, actions)  # states x critics x quantiles
        return {"entropy": float(-log_prob.mean()), "value": float(quantiles.mean())}

    def walker_actor(self) -> Actor:
        """The actor's deterministic action as an ``agents.networks.Actor``."""
        input_dim = self.view.observation_space.shape[0]
        return agents_actor(self.model, self.cfg, input_dim, self.act_dim)

    def _anchor_to(self, walker: Actor) -> None:
        """Hold the actor near ``walker`` (``agents.tqc_anchor``)."""
        cfg = self.cfg
        self.anchor = Anchor(self.model, walker, cfg.anchor_coef, cfg.anchor_steps)

    def validate(self) -> None:
        row = self.validation.validate(
            self.walker_actor(),
            IdentityNormalizer((self.obs_dim,)),
            update=self.model._n_updates,  # noqa: SLF001
            global_step=self.view.global_step,
            train_seconds=time.monotonic() - self._clock,
        )
        self._clock += row["seconds"]
        self._log.validation(row)
        best = " (best)" if row["best"] else ""
        self._say(f"{row['global_step']} steps: validation {row['average']:.1f}{best}")
        if row["best"]:
            save_checkpoint(self.run_dir / BEST_NAME, self.walker())
            # And the run's state with it, as a PPO run's: a resume never starts before a
            # best.pt on disk, from where it could train another way (and log another row).
            self.save()

    # -- files ---------------------------------------------------------------------------------

    def walker(self) -> dict[str, Any]:
        """The run's walker in the agents' checkpoint format (``agents.checkpoint``)."""
        cfg = self.cfg
        return {
            "format_version": FORMAT_VERSION,
            "env_id": cfg.env_id,
            "algo": cfg.algo,
            "config": cfg.to_dict(),
            "architecture": self.architecture,
            "actor": self.walker_actor().state_dict(),
            "critic": {k: v.clone() for k, v in self.model.critic.state_dict().items()},
            **tqc_parts(self.model),
            "normalizer": IdentityNormalizer((self.obs_dim,)).state_dict(),
            "counters": {
                "global_step": self.view.global_step,
                "updates": self.model._n_updates,  # noqa: SLF001
                "episodes": self.view.episodes,
            },
            "recent_returns": list(self.recent),
            **({"validation": self.validation.state_dict()} if self.validation else {}),
        }

    def save(self) -> None:
        """The model and buffer in a new state folder (written under a temporary name, synced,
        then renamed), then ``checkpoint.pt`` naming it (atomic), then the older folders
        removed: a kill at any point leaves one complete state named. Nothing to do where the
        named state is of this step already."""
        step, updates = self.view.global_step, self.model._n_updates  # noqa: SLF001
        if (step, updates) == self._saved_at:
            return
        name = f"{STATE_PREFIX}{step:012d}-{updates:012d}"
        for killed in self.run_dir.glob(f".{STATE_PREFIX}*.partial"):  # saves that were killed
            shutil.rmtree(killed)
        partial = self.run_dir / f".{name}.partial"
        partial.mkdir()
        self.model.save(partial / MODEL_FILE)
        self.model.save_replay_buffer(partial / BUFFER_FILE)
        for path in (partial / MODEL_FILE, partial / BUFFER_FILE):
            _fsync(path)
        shutil.rmtree(self.run_dir / name, ignore_errors=True)  # not the named one: not its state
        os.replace(partial, self.run_dir / name)
        _fsync(self.run_dir)
        self._log.flush()
        payload = self.walker()
        payload.update(
            tqc_state=name,
            view=self.view.state_dict(),
            env_state=get_env_state(self.envs),
            rng=self._rng_state(),
            **({"anchor": self.anchor.state_dict()} if self.anchor else {}),
        )
        save_checkpoint(self.run_dir / CHECKPOINT_NAME, payload)
        for old in self.run_dir.glob(f"{STATE_PREFIX}*"):
            if old.name != name:
                shutil.rmtree(old)
        self._saved_at, self._last_save = (step, updates), time.monotonic()

    def _rng_state(self) -> dict[str, Any]:
        """The generators' states: the global ones draw SB3's batches and its policy's noise,
        the action space's the uniform actions before ``learning_starts``."""
        actions = self.model.action_space.np_random.bit_generator.state
        return global_rng_state() | {"actions": actions}

    def summary(self) -> dict[str, Any]:
        elapsed = time.monotonic() - self._clock
        return {
            "run_dir": str(self.run_dir),
            "global_step": self.view.global_step,
            "updates": self.model._n_updates,  # noqa: SLF001
            "episodes": self.view.episodes,
            "train_seconds": elapsed,
            "steps_per_second": (self.view.global_step - self._start_step) / max(elapsed, 1e-9),
            "recent_mean_return": float(np.mean(self.recent)) if self.recent else float("nan"),
            **(
                {"best_validation": self.validation.best, "best_step": self.validation.best_step}
                if self.validation
                else {}
            ),
        }

    def close(self) -> None:
        if self._log is not None:
            self._log.close()
        self.envs.close()


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _state_dir(run_dir: Path, payload: dict[str, Any]) -> Path:
    """The state folder ``checkpoint.pt`` names; CheckpointError unless it is there whole and
    the checkpoint holds the rest of a run's state (``load_checkpoint`` checked the kinds of
    what is there, not that a walker's file has them)."""
    name = payload.get("tqc_state")
    where = run_dir / CHECKPOINT_NAME
    if not (isinstance(name, str) and name.startswith(STATE_PREFIX) and Path(name).name == name):
        raise CheckpointError(f"{where} names no TQC state folder (tqc_state is {name!r})")
    missing = [key for key in ("view", "env_state") if key not in payload]
    if missing:
        raise CheckpointError(f"{where} holds no {' and no '.join(missing)}: not a run's state")
    state_dir = run_dir / name
    if not state_dir.is_dir():  # a copy of the run's small files, without its replay buffer
        raise CheckpointError(
            f"{where} names {state_dir}, which is not there: a TQC run goes on only where its "
            f"state folder is; --init-from {where} starts a new run from its policy and critics"
        )
    for file in (MODEL_FILE, BUFFER_FILE):
        if not (state_dir / file).is_file():
            raise CheckpointError(f"{where} names {state_dir}, which has no {file}")
    return state_dir


def _load_model(state_dir: Path, view: LearnerView, rate: LearningRate) -> WarmStartTQC:
    """The saved model and its replay buffer, on ``view``; CheckpointError if they do not
    load (whatever their bytes) or do not fit the envs. ``rate``: the run's total may have
    been extended since."""
    try:
        model = WarmStartTQC.load(
            state_dir / MODEL_FILE, env=view, device="cpu", force_reset=False,
            custom_objects={"learning_rate": rate, "lr_schedule": rate},
        )  # fmt: skip
        model.load_replay_buffer(state_dir / BUFFER_FILE)
    except Exception as err:  # noqa: BLE001 (zip, pickle and SB3's checks raise anything)
        raise CheckpointError(
            f"the TQC state in {state_dir} does not load: {type(err).__name__}: {err}"
        ) from None
    buffer = model.replay_buffer
    if buffer is None or buffer.observations.shape[1:] != (
        view.num_envs,
        *view.observation_space.shape,
    ):
        raise CheckpointError(f"the replay buffer in {state_dir} is not of these envs")
    return model


class _Hook(BaseCallback):
    """SB3's loop calls the run back before each rollout (with ``train_freq`` 1 one vector
    step), after the previous step's transition and gradient steps: the one moment a
    checkpoint holds all of a step and nothing of the next, so a resume goes on exactly."""

    def __init__(self, run: TQCRun) -> None:
        super().__init__()
        self.run = run

    def _on_step(self) -> bool:
        return True

    def _on_rollout_start(self) -> None:
        self.run.between_steps()


def train_tqc(
    cfg: Config,
    run_dir: str | Path,
    *,
    saved: tuple[dict[str, Any], Config] | None = None,
    log: Callable[[str], None] = print,
) -> dict[str, Any]:
    """Train the TQC run in ``run_dir`` to its end: a new one from ``cfg``, or the one whose
    checkpoint and config ``saved`` holds (``agents.train.saved_run``); its summary."""
    run = (
        TQCRun.resume(run_dir, log=log, saved=saved)
        if saved is not None
        else TQCRun.start(cfg, run_dir, log)
    )
    try:
        summary = run.learn()
    finally:
        run.close()
    log(summary_line(summary))
    return summary
