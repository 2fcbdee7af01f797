"""Rollout collection: preallocated buffers, one batched forward pass per vector step."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
import torch

from agents.history import ObservationHistory, flat
from agents.networks import Actor, Critic
from agents.normalizer import RunningNormalizer
from agents.ppo import Batch
from agents.vecenv import fell


class RolloutBuffer:
    """(T, N, ...) numpy arrays with zero-copy torch views of the same memory.

    Per transition it keeps what the study's buffer keeps (state, action, reward, old mu,
    old log sigma) plus what GAE and curiosity need (value, bootstrap value, done flags,
    true next state) and whether a step ended in a fall (``Config.fall_reward``).
    Observations are stored standardized, exactly as the networks saw them.
    """

    def __init__(self, num_steps: int, num_envs: int, obs_dim: int, act_dim: int) -> None:
        t, n = num_steps, num_envs
        self.obs = np.zeros((t, n, obs_dim), np.float32)
        self.next_obs = np.zeros((t, n, obs_dim), np.float32)
        self.actions = np.zeros((t, n, act_dim), np.float32)
        self.mu = np.zeros((t, n, act_dim), np.float32)
        self.log_std = np.zeros((t, n, act_dim), np.float32)
        self.rewards = np.zeros((t, n), np.float32)  # extrinsic (env) reward
        self.values = np.zeros((t, n), np.float32)
        self.next_values = np.zeros((t, n), np.float32)  # V(true next state), see compute_gae
        self.terminated = np.zeros((t, n), bool)
        self.truncated = np.zeros((t, n), bool)
        self.fallen = np.zeros((t, n), bool)  # the step ended its episode in a fall
        # Views share memory: writing a torch row writes the numpy array and vice versa.
        self.t_obs = torch.from_numpy(self.obs)
        self.t_actions = torch.from_numpy(self.actions)
        self.t_mu = torch.from_numpy(self.mu)
        self.t_log_std = torch.from_numpy(self.log_std)
        self.t_values = torch.from_numpy(self.values)

    def flat(self, name: str) -> torch.Tensor:
        """Zero-copy (T*N, ...) torch view of one array."""
        arr = getattr(self, name)
        return torch.from_numpy(arr.reshape(-1, *arr.shape[2:]))

    def batch(self, advantages: np.ndarray, returns: np.ndarray) -> Batch:
        """The update's transitions, flattened (zero-copy), with their (T, N) advantages and
        returns."""
        return Batch(
            obs=self.flat("obs"),
            actions=self.flat("actions"),
            mu_old=self.flat("mu"),
            log_std_old=self.flat("log_std"),
            advantages=torch.from_numpy(advantages.reshape(-1)),
            returns=torch.from_numpy(returns.reshape(-1)),
            next_obs=self.flat("next_obs"),
        )


@dataclass
class Episode:
    """One finished training episode."""

    episode: int
    global_step: int
    env_index: int
    ret: float
    length: int
    fallen: bool
    terminated: bool


class RolloutCollector:
    """Steps the vector env with the current policy and fills a RolloutBuffer.

    Holds the env-side state a checkpoint needs: the latest raw observations, the stack of
    the latest ``obs_history`` of them that the networks see (``agents.history``; reset where
    an episode starts, carried across rollouts), and the running return/length of each env's
    current episode.
    """

    def __init__(
        self,
        envs: gym.vector.VectorEnv,
        actor: Actor,
        critic: Critic,
        normalizer: RunningNormalizer,
        generator: torch.Generator,
        obs_history: int = 1,
    ) -> None:
        self.envs = envs
        self.actor = actor
        self.critic = critic
        self.normalizer = normalizer
        self.generator = generator
        n = envs.num_envs
        self.obs_raw = np.zeros((n, *envs.single_observation_space.shape), np.float32)
        self.history = ObservationHistory(obs_history, n, self.obs_raw.shape[1])
        self.ep_return = np.zeros(n, np.float64)
        self.ep_length = np.zeros(n, np.int64)
        self.episodes = 0

    def reset(self) -> None:
        """First reset of a run (the env factory holds the seed)."""
        obs, _ = self.envs.reset()
        self.obs_raw = np.asarray(obs, np.float32)
        self.history.restart(self.obs_raw)
        self.normalizer.update(self.obs_raw)

    def start_new_episodes(self, obs: np.ndarray) -> None:
        """Drop the episodes under way: the envs have just started new ones at ``obs`` (a
        resume whose env snapshot does not fit the envs). The normalizer is left as it is."""
        self.obs_raw = np.asarray(obs, np.float32)
        self.history.restart(self.obs_raw)
        self.ep_return[:] = 0.0
        self.ep_length[:] = 0

    def replace_latest(self, obs: np.ndarray) -> None:
        """The envs' observations in place of the saved latest ones (a resume whose replay
        did not reach the saved state); the episodes go on."""
        self.obs_raw = np.asarray(obs, np.float32)
        self.history.frames[:, -1] = self.obs_raw

    def state_dict(self) -> dict[str, Any]:
        return {
            "obs_raw": torch.from_numpy(self.obs_raw.copy()),
            "ep_return": torch.from_numpy(self.ep_return.copy()),
            "ep_length": torch.from_numpy(self.ep_length.copy()),
            "episodes": self.episodes,
            "history": torch.from_numpy(self.history.frames.copy()),
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.obs_raw = state["obs_raw"].numpy().copy()
        self.ep_return = state["ep_return"].numpy().copy()
        self.ep_length = state["ep_length"].numpy().copy()
        self.episodes = int(state["episodes"])
        if "history" in state:
            self.history.load(state["history"].numpy())
        else:  # a checkpoint from before the history: its networks saw the latest obs alone
            self.history.restart(self.obs_raw)

    @torch.no_grad()
    def collect(self, buf: RolloutBuffer, global_step: int) -> list[Episode]:
        """Fill ``buf`` with ``num_steps`` vector steps; return the episodes that finished."""
        finished: list[Episode] = []
        num_steps, n = buf.rewards.shape
        std = torch.exp(self.actor.log_std)
        # Bootstrap values for steps that ended an episode by time limit (0 for termination).
        boot = np.zeros((num_steps, n), np.float32)
        for t in range(num_steps):
            buf.obs[t] = self._network_input(self.history.frames)
            obs_t = buf.t_obs[t]
            mu = self.actor(obs_t)
            buf.t_values[t] = self.critic(obs_t)
            noise = torch.randn(mu.shape, generator=self.generator)
            buf.t_actions[t] = mu + std * noise  # a = mu + sigma * z
            buf.t_mu[t] = mu
            buf.t_log_std[t] = self.actor.log_std
            # Unclipped actions stay in the buffer (their log-prob is what PPO needs);
            # the env gets them clipped to its box.
            next_raw, reward, term, trunc, info = self.envs.step(np.clip(buf.actions[t], -1.0, 1.0))
            next_raw = np.asarray(next_raw, np.float32)
            global_step += n
            buf.rewards[t] = reward
            buf.terminated[t] = term
            buf.truncated[t] = trunc
            buf.fallen[t] = False
            self.normalizer.update(next_raw)
            self.history.push(next_raw)
            buf.next_obs[t] = self._network_input(self.history.frames)
            self.ep_return += reward
            self.ep_length += 1
            done = np.logical_or(term, trunc)
            if done.any():
                idx = np.flatnonzero(done)
                final = np.stack([info["final_obs"][i] for i in idx]).astype(np.float32)
                # The true next state of a finished episode is its final obs, not the reset
                # obs; the next episode's stack starts afresh from the reset obs.
                buf.next_obs[t, idx] = self._network_input(self.history.with_last(final, idx))
                self.history.restart(next_raw[idx], idx)
                cut = idx[~term[idx]]
                if cut.size:
                    boot[t, cut] = self.critic(torch.from_numpy(buf.next_obs[t, cut])).numpy()
                for i in idx:
                    self.episodes += 1
                    buf.fallen[t, i] = fell(info, int(i), float(reward[i]), bool(term[i]))
                    finished.append(
                        Episode(
                            episode=self.episodes,
                            global_step=global_step,
                            env_index=int(i),
                            ret=float(self.ep_return[i]),
                            length=int(self.ep_length[i]),
                            fallen=bool(buf.fallen[t, i]),
                            terminated=bool(term[i]),
                        )
                    )
                    self.ep_return[i] = 0.0
                    self.ep_length[i] = 0
            self.obs_raw = next_raw
        # V(s'_t): the next row's value inside an episode, the bootstrap value where one ended.
        last_value = self.critic(torch.from_numpy(self._network_input(self.history.frames))).numpy()
        following = np.concatenate([buf.values[1:], last_value[None]], 0)
        done_all = np.logical_or(buf.terminated, buf.truncated)
        buf.next_values[:] = np.where(done_all, boot, following)
        return finished

    def _network_input(self, frames: np.ndarray) -> np.ndarray:
        """(n, k, d) raw frames, each standardized alike, side by side."""
        return flat(self.normalizer.normalize(frames))
