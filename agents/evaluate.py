"""The study's test: N episodes with a frozen policy, and its table.

Episode ``g`` (0-based, in the order of the table) always starts from the env seed derived
from (seed, g) (see ``agents.vecenv``), and the policy acts on each observation alone (not as
a batch, whose matmuls round differently for other sizes), so with the deterministic policy
each episode's return does not depend on ``--num-envs`` (tested, bit for bit). Each env slot
i plays episodes i, i + N, i + 2N, ...; taking the first ``episodes`` that *finish* instead
would over-count short (fallen) episodes.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch

from agents.checkpoint import load_checkpoint, load_module_state
from agents.config import SPLIT_SEEDS, Config
from agents.errors import UsageError
from agents.history import ObservationHistory, flat, network_input_dim
from agents.networks import Actor
from agents.normalizer import IdentityNormalizer, RunningNormalizer
from agents.obstacles import CourseTally, final_x, format_obstacles, obstacle_table
from agents.vecenv import check_env_id, check_spaces, fell, make_vector_env
from bipedal_mj.vector import PlanarBipedVectorEnv

SOLVED_SCORE = 300.0
SOLVED_WINDOW = 100


class Policy:
    """Actor + frozen observation statistics as a callable: obs -> action in [-1, 1].

    Accepts one observation (obs_dim,) or a batch (n, obs_dim).  Deterministic = the mean
    action mu(s); stochastic = mu + sigma * z with its own seeded generator.

    A walker with memory (``obs_history`` > 1, ``agents.history``) keeps the latest
    observations of each row: call ``reset`` where an episode starts (all rows, or the rows
    whose next observation is a new episode's first); a new batch size starts every row anew.
    """

    def __init__(
        self,
        actor: Actor,
        normalizer: RunningNormalizer,
        deterministic: bool = True,
        seed: int = 0,
        obs_history: int = 1,
    ) -> None:
        self.actor = actor.eval()
        self.normalizer = normalizer
        self.normalizer.frozen = True  # evaluation must not move the statistics
        self.deterministic = deterministic
        self.generator = torch.Generator().manual_seed(seed)
        self.obs_history = obs_history
        self._history: ObservationHistory | None = None
        self._starting: np.ndarray | None = None  # rows whose next obs starts an episode

    def reset(self, rows: np.ndarray | None = None) -> None:
        """The next observation of ``rows`` (every row when None) starts a new episode."""
        if self._starting is None or rows is None:
            self._history, self._starting = None, None
        else:
            self._starting[rows] = True

    def _frames(self, obs: np.ndarray) -> np.ndarray:
        """The rows' stacks of raw frames with ``obs`` as their newest, (n, k, d)."""
        rows = obs.reshape(-1, obs.shape[-1])
        if self._history is None or self._history.frames.shape[0] != rows.shape[0]:
            self._history = ObservationHistory(self.obs_history, *rows.shape)
            self._starting = np.ones(rows.shape[0], bool)
        self._history.push(rows)
        starting = np.flatnonzero(self._starting)
        self._history.restart(rows[starting], starting)
        self._starting[:] = False
        return self._history.frames

    @torch.no_grad()
    def __call__(self, obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs, np.float32)
        if self.obs_history > 1:
            stacked = flat(self.normalizer.normalize(self._frames(obs)))
            x = torch.from_numpy(stacked.reshape(*obs.shape[:-1], -1))
        else:
            x = torch.from_numpy(self.normalizer.normalize(obs))
        # Row by row: a batched matmul's last bits depend on the batch size, and the walker is
        # chaotic enough to turn them into another return, so an episode's result would depend
        # on --num-envs. One observation at a time, it depends on the observation alone.
        mu = torch.cat([self.actor(row) for row in x.reshape(-1, 1, x.shape[-1])]).reshape(
            *x.shape[:-1], -1
        )
        if not self.deterministic:
            mu = mu + torch.exp(self.actor.log_std) * torch.randn(
                mu.shape, generator=self.generator
            )
        return np.clip(mu.numpy(), -1.0, 1.0)


def load_policy(path: str | Path, deterministic: bool = True, seed: int = 0) -> tuple[Policy, dict]:
    """Policy from a checkpoint file or run directory, and the checkpoint's payload."""
    payload = load_checkpoint(path)
    cfg = Config.from_dict(payload["config"])
    if cfg.algo == "tqc" and not deterministic:
        raise UsageError(
            "a tqc walker plays deterministically only: its exploration noise depends on the "
            "state, which this policy does not model (drop --stochastic)"
        )
    arch = payload["architecture"]
    input_dim = network_input_dim(arch["obs_dim"], cfg.obs_history)
    actor = Actor(input_dim, arch["act_dim"], cfg.actor_hidden, cfg.log_std_init)
    load_module_state(actor, payload["actor"], "actor")
    norm_cls = RunningNormalizer if cfg.normalize_obs else IdentityNormalizer
    normalizer = norm_cls((arch["obs_dim"],), cfg.obs_clip)
    normalizer.load_state_dict(payload["normalizer"])
    return Policy(actor, normalizer, deterministic, seed, cfg.obs_history), payload


def check_policy_fits(payload: dict, env_id: str) -> None:
    """UsageError unless ``env_id``'s spaces are the 1-D boxes the checkpoint's policy was made
    for (same observation and action sizes)."""
    spec = check_env_id(env_id)
    env = gym.make(spec.id)
    try:
        obs_space, act_space = env.observation_space, env.action_space
    finally:
        env.close()
    arch = payload["architecture"]
    want = f"a Box({arch['obs_dim']},) observation and a Box({arch['act_dim']},) action"
    for space, size in ((obs_space, arch["obs_dim"]), (act_space, arch["act_dim"])):
        if not (isinstance(space, gym.spaces.Box) and space.shape == (size,)):
            raise UsageError(
                f"{env_id} does not fit this policy: it needs {want}, the env has "
                f"{obs_space} and {act_space}"
            )


def cross_machine_tolerance(std: float, episodes: int = SOLVED_WINDOW) -> float:
    """How far a walker's mean over ``episodes`` test episodes may move on another machine:
    three standard errors of the difference of two independent means, for episodes whose
    returns spread by ``std``. The returns are not bit-for-bit across x86-64 CPUs (torch's
    kernel dispatch, numba's host target), and a chaotic walker turns a last-bit difference
    into another episode, so two machines' episodes are as good as independent draws
    (measured: docs/solve/machines/README.md)."""
    return 3.0 * math.sqrt(2.0 * std**2 / episodes)


@dataclass
class EvalResult:
    """Per-episode returns and falls, in episode order."""

    env_id: str
    deterministic: bool
    seed: int
    returns: list[float]
    lengths: list[int]
    fallen: list[bool]
    env_kwargs: dict[str, Any] = field(default_factory=dict)  # the env's, beyond its id's
    # Each reward term's sum per episode, where the env's info reports the terms (``reward_*``,
    # as PlanarBiped's and Gymnasium's MuJoCo envs do; Box2D's does not): what a return is made of.
    reward_terms: dict[str, list[float]] = field(default_factory=dict)
    # On hardcore courses of the native env (which tells its courses): per episode, where it
    # stopped short of the course's end, by a fall or at the time limit (an obstacle's kind,
    # "grass", or "" where it finished), and the kinds of the obstacles it reached, in order
    # (``agents.obstacles``).
    stopped_at: list[str] = field(default_factory=list)
    reached: list[list[str]] = field(default_factory=list)

    @property
    def first_window_mean(self) -> float:
        """Mean of the first 100 episodes (all, if fewer): the solved criterion used here."""
        return float(np.mean(self.returns[:SOLVED_WINDOW]))

    @property
    def best_window_mean(self) -> float:
        """Best mean over any 100 consecutive episodes (all, if fewer)."""
        r = np.asarray(self.returns, np.float64)
        w = min(SOLVED_WINDOW, len(r))
        c = np.concatenate([[0.0], np.cumsum(r)])
        return float(np.max((c[w:] - c[:-w]) / w))

    def summary(self) -> dict[str, float | int | bool | str]:
        r = np.asarray(self.returns, np.float64)
        return {
            "env_id": self.env_id,
            "env_kwargs": self.env_kwargs,
            "policy": "deterministic" if self.deterministic else "stochastic",
            "seed": self.seed,
            "episodes": len(r),
            "max": float(r.max()),
            "average": float(r.mean()),
            "min": float(r.min()),
            "std": float(r.std()),
            "passing_rate": 1.0 - float(np.mean(self.fallen)),
            "first_100_mean": self.first_window_mean,
            "best_100_mean": self.best_window_mean,
            "solved": bool(len(r) >= SOLVED_WINDOW and self.first_window_mean >= SOLVED_SCORE),
            "reward_terms_mean": {k: float(np.mean(v)) for k, v in self.reward_terms.items()},
            **(
                {"obstacles": obstacle_table(self.stopped_at, self.fallen, self.reached)}
                if self.reached
                else {}
            ),
        }


def run_episodes(
    policy: Policy,
    env_id: str,
    episodes: int,
    seed: int = SPLIT_SEEDS["test"],
    num_envs: int = 16,
    env_kwargs: dict[str, Any] | None = None,
) -> EvalResult:
    """Play ``episodes`` episodes on a vector env (made with ``env_kwargs``), batched over
    ``num_envs``. ``policy`` is any batch-in, batch-out callable with a ``deterministic``
    flag (``Policy``, or an SB3 model's wrapper); where it has a ``reset`` (a policy with
    memory), it hears of every episode's start."""
    reset = getattr(policy, "reset", lambda rows=None: None)
    if episodes <= 0 or num_envs <= 0:
        raise UsageError("episodes and num_envs must be positive")
    num_envs = min(num_envs, episodes)
    envs = make_vector_env(env_id, num_envs, seed, env_kwargs=env_kwargs)
    try:
        check_spaces(envs)
        obs, _ = envs.reset()
        reset()
        # The native env tells each row's course; Box2D's, in a SyncVectorEnv, does not.
        hardcore = isinstance(envs, PlanarBipedVectorEnv) and envs.options.hardcore
        tally = CourseTally(envs.terrains, episodes) if hardcore else None
        returns = np.full(episodes, np.nan)
        lengths = np.zeros(episodes, np.int64)
        fallen = np.zeros(episodes, bool)
        ep_ret = np.zeros(num_envs)
        ep_len = np.zeros(num_envs, np.int64)
        k = np.zeros(num_envs, np.int64)  # episodes finished per slot
        done_count = 0
        names: list[str] | None = None  # the reward terms the env reports
        while done_count < episodes:
            obs, reward, term, trunc, info = envs.step(policy(obs))
            done = np.logical_or(term, trunc)
            reset(np.flatnonzero(done))  # the envs reset those rows (SAME_STEP)
            if names is None:
                names = sorted(key for key in info if key.startswith("reward_"))
                ep_terms, terms = np.zeros((num_envs, len(names))), np.zeros((episodes, len(names)))
            ep_terms += step_terms(info, names, done)
            ep_ret += reward
            ep_len += 1
            for i in np.flatnonzero(done):
                g = i + k[i] * num_envs
                if g < episodes:
                    returns[g], lengths[g] = ep_ret[i], ep_len[i]
                    fallen[g] = fell(info, int(i), float(reward[i]), bool(term[i]))
                    terms[g] = ep_terms[i]
                    if tally is not None:
                        stopped = bool(fallen[g] or trunc[i])
                        tally.finished(g, i, final_x(info, int(i)), stopped)
                    done_count += 1
                k[i] += 1
                ep_ret[i], ep_len[i], ep_terms[i] = 0.0, 0, 0.0
            if tally is not None and done.any():
                tally.started(np.flatnonzero(done), envs.terrains)
    finally:
        envs.close()
    return EvalResult(
        env_id, policy.deterministic, seed, returns.tolist(), lengths.tolist(), fallen.tolist(),
        dict(env_kwargs or {}), {name: terms[:, j].tolist() for j, name in enumerate(names)},
        *((tally.stopped_at, tally.reached) if tally is not None else ()),
    )  # fmt: skip


def _keywords(env_kwargs: dict[str, Any]) -> str:
    return "".join(f" {key}={value}" for key, value in env_kwargs.items())


def step_terms(info: dict[str, Any], names: list[str], done: np.ndarray) -> np.ndarray:
    """(num_envs, len(names)): this step's reward terms; a finished episode's from its
    ``final_info`` (SAME_STEP autoreset puts the new episode's reset info in ``info``)."""
    if not names:
        return np.zeros((len(done), 0))
    # A SyncVectorEnv whose envs all ended at once reports only their resets' info.
    zeros = np.zeros(len(done))
    out = np.column_stack([np.asarray(info.get(n, zeros), np.float64) for n in names])
    final = info.get("final_info", {})
    for j, name in enumerate(names):
        if done.any() and name in final:
            out[done, j] = np.asarray(final[name], np.float64)[done]
    return out


def format_table(result: EvalResult, source: str = "") -> str:
    """The study's table (Markdown) plus a line stating the solved criterion."""
    s = result.summary()
    head = f"evaluation of {source} " if source else "evaluation "
    lines = [
        f"{head}on {s['env_id']}{_keywords(result.env_kwargs)} ({s['policy']} policy, "
        f"seed {s['seed']})",
        "",
        "| episodes | max | average | min | std | passing rate | solved |",
        "|---|---|---|---|---|---|---|",
        f"| {s['episodes']} | {s['max']:.1f} | {s['average']:.1f} | {s['min']:.1f} | "
        f"{s['std']:.1f} | {s['passing_rate']:.3f} | {'yes' if s['solved'] else 'no'} |",
        "",
    ]
    if "obstacles" in s:
        lines.append(f"where episodes stopped: {format_obstacles(s['obstacles'])}")
    if s["reward_terms_mean"]:
        parts = [f"{k.removeprefix('reward_')} {v:.1f}" for k, v in s["reward_terms_mean"].items()]
        lines.append(f"the average episode's reward terms: {', '.join(parts)}")
    lines += [
        f"solved = average of the first {SOLVED_WINDOW} episodes >= {SOLVED_SCORE:.0f} "
        f"(it is {s['first_100_mean']:.1f}); best {SOLVED_WINDOW}-episode window "
        f"{s['best_100_mean']:.1f}; overall average {s['average']:.1f}; passing = did not fall",
    ]
    return "\n".join(lines)


def evaluate(
    path: str | Path,
    episodes: int = 1000,
    *,
    stochastic: bool = False,
    seed: int = SPLIT_SEEDS["test"],
    num_envs: int = 16,
    env_id: str | None = None,
    json_out: str | Path | None = None,
    torch_threads: int = 1,
    env_kwargs: dict[str, Any] | None = None,
) -> EvalResult:
    """Evaluate a checkpoint (or run dir); ``env_id`` overrides the env it was trained on, and
    ``env_kwargs`` are the env's keyword arguments (None: the plain id, whatever the run
    trained with, such as domain randomization)."""
    torch.set_num_threads(torch_threads)
    policy, payload = load_policy(path, deterministic=not stochastic, seed=seed)
    env_id = env_id or payload["env_id"]
    check_policy_fits(payload, env_id)
    result = run_episodes(policy, env_id, episodes, seed, num_envs, env_kwargs)
    if json_out is not None:
        # As given (a shipped name or a run's path), not resolved: the file travels.
        episodes = asdict(result)
        del episodes["reached"]  # a dozen obstacles an episode: the summary's table counts them
        data = {**result.summary(), "checkpoint": str(path), **episodes}
        Path(json_out).write_text(json.dumps(data, indent=1) + "\n")
    return result
