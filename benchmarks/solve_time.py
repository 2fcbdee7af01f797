"""Wall-clock time to solve: our PPO on PlanarBiped-v1 against RL Zoo's PPO, one after the other.

"Solved" is what the README means by it: the deterministic walker averages 300 over 100 test
episodes. Both trainers are judged by one harness: every ``--eval-every`` env steps the current
policy (its mean action, on its own observation statistics) plays ``--eval-episodes``
validation episodes (seed 2000, apart from the test seeds) of the env it trains on. When their
average reaches 300, the same walker plays ``--test-episodes`` test episodes (seed 1000); the
**time to solve** is the training time of the first walker that averages 300 on both. The
test episodes choose nothing: they only confirm that the walker the clock stopped for is a
solved one (a validation average alone crosses 300 by chance: walkers stopped at their first
crossing scored 298.7, 298.2 and 285.4 on the test episodes). The first crossing is printed
too. A run stops at its time to solve, or at its cap. The clock is training time: it stops
while the harness evaluates, on both sides alike. The walker a run stopped with (solved, at
its cap or, with ``--train-to-end``, at its end) is validated if its last evaluation was of an
earlier one and tested. A preset that chooses its walker on validation episodes
(``validate_every``) is validated by the harness instead, on the same episodes, and its run
ends with the best walker the harness validated (kept as ``best.pt`` with ``--keep``). The 100
validation episodes are Gym's solved window; fewer stop too early (20 stopped a walker at
300.8 that averaged 291.0 on the test episodes).

Ours trains with ``--preset`` (default ``solve``; it also stops at the preset's
``total_steps``, or ``--total-steps``, over which its learning rates anneal) on the threads the
preset picks (every core for its env and for torch; ``--env-threads`` and ``--torch-threads``
set them), and SB3 on as many torch threads. (Until 2026-12-20 ours ran on 2 env threads and 1
torch thread, SB3 on 1: ``--env-threads 2 --torch-threads 1 --sb3-torch-threads 1`` reruns the
earlier commands as they ran.) Stable-Baselines3 trains with RL Zoo's
BipedalWalker-v3 hyperparameters, as RL Zoo runs them (SB3's DummyVecEnv, VecNormalize), on
each of ``--sb3-envs``: by default the same env, PlanarBiped-v1; add BipedalWalker-v3 for
what a Box2D user runs today. Each side runs once per seed, and the medians are compared.

``--train-to-end`` keeps our runs training to their ``total_steps`` after they solve (the
time is still the first solved walker's) and tests the walker they end with: one run per seed gives
both the time to solve and whether the preset's walker solves. ``--keep DIR`` keeps our runs'
directories there (config, logs and the final checkpoint; the logs' times include the
evaluations) instead of discarding them. ``--sb3-seeds`` with no seeds runs ours alone,
``--seeds`` with none and ``--sb3-seeds S ...`` SB3 alone. Each evaluation is printed as it
happens.

    python -m benchmarks.solve_time [--seeds 0 1 2] [--sb3-seeds 0] [--max-minutes 30]
        [--sb3-max-minutes 30] [--sb3-envs PlanarBiped-v1 BipedalWalker-v3]
        [--train-to-end] [--total-steps N] [--keep DIR]

The last lines are the ratios of the median times to solve (SB3 / ours), per SB3 env.
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import math
import statistics
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from agents.checkpoint import BEST_NAME, save_checkpoint
from agents.config import SPLIT_SEEDS, Config, get_preset
from agents.evaluate import Policy, run_episodes
from agents.threads import pick_threads
from benchmarks.sb3_zoo import zoo_ppo

TARGET = 300.0


@dataclass
class Outcome:
    """One training run: when it first held a solved walker, and the walker it stopped with."""

    minutes: float  # training time to the first walker at TARGET on validation and test; inf
    steps: int  # env steps at that moment (at the end if never solved)
    crossing_minutes: float  # training time to the first validation average of TARGET; inf
    end_minutes: float  # training time when the run stopped
    end_steps: int
    validation: float  # the validation average of the walker it stopped with
    test: float = math.nan  # ... and its test average and passing rate
    test_passing: float = math.nan

    def line(self) -> str:
        if math.isfinite(self.minutes):
            reached = f"solved at {self.minutes:.1f} min, {self.steps} steps"
        else:
            reached = "not solved"
        if math.isfinite(self.crossing_minutes):
            crossing = f"validation first 300 at {self.crossing_minutes:.1f} min"
        else:
            crossing = "validation never 300"
        end = f"stopped at {self.end_minutes:.1f} min, {self.end_steps} steps"
        test = f"test average {self.test:.1f}, passing {self.test_passing:.2f}"
        return f"{reached} ({crossing}); {end}: validation {self.validation:.1f}, {test}"


class _Harness:
    """The shared judge: a training clock that stops while it plays validation episodes."""

    def __init__(
        self,
        env_id: str,
        args: argparse.Namespace,
        max_minutes: float,
        to_end: bool = False,
        keep_best: bool = False,
        on_best: Callable[[], None] | None = None,
    ) -> None:
        self.env_id, self.args, self.cap_s, self.to_end = env_id, args, 60 * max_minutes, to_end
        # A preset that chooses its walker on validation episodes ends with its best one: the
        # harness's validations are then that choice (``on_best`` is told of each new best).
        self.keep_best, self.on_best = keep_best, on_best
        self.best: tuple[float, Policy, int] | None = None  # (average, walker, steps)
        self.start, self.evaluating_s = time.perf_counter(), 0.0
        self.next_eval, self.last = args.eval_every, -math.inf
        self.solved_at: tuple[float, int] | None = None  # (training seconds, steps)
        self.crossed_at: float | None = None  # training seconds at the first validation 300
        self.trace: list[tuple[int, float, float]] = []  # (steps, training minutes, average)

    @property
    def training_s(self) -> float:
        return time.perf_counter() - self.start - self.evaluating_s

    def done(self, steps: int, policy: Callable[[], Policy]) -> bool:
        """Whether to stop at ``steps`` (evaluating ``policy()`` when an evaluation is due).
        With ``to_end`` the first solved walker is recorded but does not stop the run."""
        if steps >= self.next_eval:
            self.next_eval += self.args.eval_every
            if self._validate(policy(), steps) and not self.to_end:
                return True
        return self.training_s > self.cap_s

    def _validate(self, policy: Policy, steps: int) -> bool:
        """Play the validation episodes off the clock; record and print their average. At
        TARGET, before the run is solved, confirm on the test episodes (also off the clock).
        True if this walker is the first solved one (``solved_at`` then holds this moment)."""
        clock, t0 = self.training_s, time.perf_counter()
        self.last = run_episodes(
            policy, self.env_id, self.args.eval_episodes, SPLIT_SEEDS["validation"],
            num_envs=self.args.eval_episodes,
        ).summary()["average"]  # fmt: skip
        self.trace.append((steps, clock / 60, self.last))
        line = f"  {steps} steps, {clock / 60:.1f} min: validation {self.last:.1f}"
        if self.keep_best and (self.best is None or self.last > self.best[0]):
            self.best = (self.last, policy, steps)
            if self.on_best is not None:
                self.on_best()
        solved = False
        if self.last >= TARGET and self.solved_at is None:
            if self.crossed_at is None:
                self.crossed_at = clock
            test = self._test(policy)["average"]
            solved = test >= TARGET
            line += f", test {test:.1f}" + (": solved" if solved else "")
            if solved:
                self.solved_at = (clock, steps)
        self.evaluating_s += time.perf_counter() - t0
        print(line, flush=True)
        return solved

    @property
    def swaps_in_best(self) -> bool:
        """Whether the run ends with its best validated walker rather than its last: a preset
        that validates and a run that did not stop at a solved walker."""
        stopped_at_solve = self.solved_at is not None and not self.to_end
        return self.keep_best and self.best is not None and not stopped_at_solve

    def _test(self, policy: Policy) -> dict:
        """The test episodes' summary (the README's tables' episodes, seed 1000)."""
        episodes = max(self.args.test_episodes, 1)
        return run_episodes(policy, self.env_id, episodes, num_envs=min(episodes, 100)).summary()

    def outcome(self, policy: Policy, steps: int) -> Outcome:
        """The run that stopped at ``steps`` with ``policy``: validated (again, if its last
        evaluation was of an earlier walker) and tested. With ``keep_best`` a run that trained
        on (to its end or its cap) stops with its best validated walker, and that one is
        tested; a run stopped at its first solved walker stops with that one."""
        end_clock = self.training_s
        if not self.trace or self.trace[-1][0] != steps:
            self._validate(policy, steps)
        validation = self.last
        if self.swaps_in_best:
            validation, policy, best_steps = self.best
            print(f"  its walker: the best validated one, at {best_steps} steps", flush=True)
        seconds, first = self.solved_at or (math.inf, steps)
        crossed = math.inf if self.crossed_at is None else self.crossed_at
        out = Outcome(seconds / 60, first, crossed / 60, end_clock / 60, steps, validation)
        if self.args.test_episodes > 0:
            s = self._test(policy)
            out.test, out.test_passing = s["average"], s["passing_rate"]
        return out


def _kept_dir(args: argparse.Namespace, seed: int) -> Path:
    return args.keep / f"{args.preset}-seed{seed}"


def ours(env_id: str, args: argparse.Namespace, seed: int) -> Outcome:
    from agents.train import Run

    cfg = get_preset(args.preset).replace(
        env_id=env_id, seed=seed, env_threads=args.env_threads, torch_threads=args.torch_threads
    )
    if args.total_steps is not None:
        cfg = cfg.replace(total_steps=args.total_steps)
    with contextlib.ExitStack() as stack:
        if args.keep is None:
            out = Path(stack.enter_context(tempfile.TemporaryDirectory()))
        else:
            out = _kept_dir(args, seed)
        run = stack.enter_context(Run.start(cfg, out, log=lambda _: None))

        def policy() -> Policy:  # copies: evaluating freezes the statistics it is given
            actor, normalizer = copy.deepcopy(run.agent.actor), copy.deepcopy(run.agent.normalizer)
            return Policy(actor, normalizer, obs_history=cfg.obs_history)

        def keep_walker() -> None:  # the preset's walker, as its own run would keep it
            if args.keep is not None:
                save_checkpoint(out / BEST_NAME, run.state_dict())

        # Built, as SB3's model is, off the clock. A preset that validates (validate_every) is
        # validated by the harness instead, on the same episodes; its run's walker is the best.
        judge = _Harness(
            env_id, args, args.max_minutes, to_end=args.train_to_end,
            keep_best=cfg.validate_every > 0, on_best=keep_walker,
        )  # fmt: skip
        while not run.done:
            run.step()
            if judge.done(run.global_step, policy):
                break
        if args.keep is not None:
            run.save()  # where it ended, for `python -m agents train --resume DIR`
            if cfg.validate_every and not judge.swaps_in_best:  # it stopped at a solved walker
                keep_walker()  # the walker `python -m agents evaluate DIR` plays
        return judge.outcome(policy(), run.global_step)


class _SB3Policy:
    """An SB3 model on its VecNormalize statistics, as ``run_episodes`` plays a policy (the
    statistics stand still while it plays: training is paused). It predicts for the whole
    batch at once, so its last bits may depend on how many episodes play together."""

    deterministic = True

    def __init__(self, model, venv) -> None:
        self.model, self.venv = model, venv

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return self.model.predict(self.venv.normalize_obs(obs), deterministic=True)[0]


def sb3(env_id: str, args: argparse.Namespace, seed: int) -> Outcome:
    import torch
    from stable_baselines3.common.callbacks import BaseCallback

    torch.set_num_threads(args.sb3_torch_threads)  # set here, not left to whatever ran before
    model, venv = zoo_ppo(env_id, seed)
    judge = _Harness(env_id, args, args.sb3_max_minutes)

    class StopAtTarget(BaseCallback):
        def _on_step(self) -> bool:
            return not judge.done(self.num_timesteps, lambda: _SB3Policy(model, venv))

    model.learn(total_timesteps=10**9, callback=StopAtTarget())
    try:
        return judge.outcome(_SB3Policy(model, venv), model.num_timesteps)
    finally:
        venv.close()


def _median(minutes: list[float], cap: float) -> float:
    """The median, with runs that did not solve counted at the cap; inf if the median
    itself is one of those (then the cap is only a lower bound)."""
    median = statistics.median([min(m, cap) for m in minutes])
    return math.inf if median >= cap else median


def _ratio(theirs: float, ours_min: float, cap: float) -> str:
    if math.isinf(ours_min):
        return "undefined (our median did not reach it within the cap)"
    if math.isinf(theirs):
        return f"> {cap / ours_min:.2f}x (SB3's median did not reach it within its cap)"
    return f"{theirs / ours_min:.2f}x"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default=Config.env_id)
    parser.add_argument("--preset", default="solve")
    parser.add_argument("--env-threads", type=int, default=0, help="ours; 0: every core")
    parser.add_argument("--torch-threads", type=int, default=0, help="ours; 0: every core")
    parser.add_argument("--sb3-envs", nargs="+", default=[Config.env_id])
    parser.add_argument("--seeds", type=int, nargs="*", default=[0], help="ours; none: SB3 alone")
    parser.add_argument("--sb3-seeds", type=int, nargs="*", help="default: --seeds; none: no SB3")
    parser.add_argument("--max-minutes", type=float, default=30.0, help="cap for each of ours")
    parser.add_argument("--sb3-max-minutes", type=float, help="default: --max-minutes")
    parser.add_argument(
        "--sb3-torch-threads", type=int, default=0,
        help="0: as many as ours (--torch-threads; every core where that is 0)",
    )  # fmt: skip
    parser.add_argument("--eval-every", type=int, default=250_000, help="env steps")
    parser.add_argument("--eval-episodes", type=int, default=100)
    parser.add_argument(
        "--test-episodes", type=int, default=100,
        help="confirm a validation 300 (and test the final walker) on these; 0: no final test",
    )  # fmt: skip
    parser.add_argument(
        "--train-to-end", action="store_true",
        help="ours: train on to total_steps after it solves; test the walker it ends with",
    )  # fmt: skip
    parser.add_argument("--total-steps", type=int, help="ours: instead of the preset's")
    parser.add_argument("--keep", type=Path, help="ours: keep each run in DIR/PRESET-seedS")
    args = parser.parse_args()
    if args.sb3_seeds is None:
        args.sb3_seeds = args.seeds
    if not args.seeds and not args.sb3_seeds:
        parser.error("nothing to run: give --seeds (ours) or --sb3-seeds (SB3) one or more seeds")
    for seed in args.seeds if args.keep is not None else []:  # before any run takes minutes
        kept = _kept_dir(args, seed)
        if kept.exists() and any(kept.iterdir()):
            parser.error(f"{kept} is not empty; --keep needs a fresh directory")
    if args.sb3_max_minutes is None:
        args.sb3_max_minutes = args.max_minutes
    env_threads, torch_threads, picked = pick_threads(
        args.env_threads, args.torch_threads, get_preset(args.preset).num_envs
    )
    args.sb3_torch_threads = args.sb3_torch_threads or torch_threads
    print(f"ours on {picked}; SB3 on torch threads {args.sb3_torch_threads}, its DummyVecEnv "
          f"stepping its envs on one", flush=True)  # fmt: skip
    print(f"solved = {args.eval_episodes} validation episodes average {TARGET:.0f}, checked every "
          f"{args.eval_every} steps, and the same walker averages {TARGET:.0f} on "
          f"{max(args.test_episodes, 1)} test episodes; clocks stop while evaluating",
          flush=True)  # fmt: skip
    ours_min = []
    for seed in args.seeds:
        out = ours(args.env, args, seed)
        ours_min.append(out.minutes)
        print(f"ours ({args.preset}, {env_threads} env / {torch_threads} torch threads) on "
              f"{args.env}, seed {seed}: "
              f"{out.line()}", flush=True)  # fmt: skip
    median_ours = _median(ours_min, args.max_minutes) if ours_min else None
    if median_ours is not None:
        print(f"ours: median {median_ours:.1f} min over {len(ours_min)} seeds", flush=True)
    theirs = {}
    for env_id in args.sb3_envs if args.sb3_seeds else []:
        minutes = []
        for seed in args.sb3_seeds:
            out = sb3(env_id, args, seed)
            minutes.append(out.minutes)
            print(f"SB3 PPO (RL Zoo) on {env_id}, seed {seed}: {out.line()}", flush=True)
        theirs[env_id] = _median(minutes, args.sb3_max_minutes)
        print(f"SB3 on {env_id}: median {theirs[env_id]:.1f} min over {len(minutes)} seeds")
    for env_id, median in theirs.items() if median_ours is not None else []:
        ratio = _ratio(median, median_ours, args.sb3_max_minutes)
        print(f"SB3 / ours, SB3 on {env_id}: {ratio}")


if __name__ == "__main__":
    main()
