"""Wall-clock time to solve: our PPO on PlanarBiped-v0 against RL Zoo's PPO, one after the other.

Ours trains with ``--preset`` (default ``solve``) on ``--env`` (default PlanarBiped-v0);
Stable-Baselines3 trains with RL Zoo's BipedalWalker-v3 hyperparameters (as RL Zoo runs them,
on SB3's DummyVecEnv) on each of ``--sb3-envs``: by default the same env, PlanarBiped-v0;
add BipedalWalker-v3 for what a Box2D user runs today. Each stops when the mean return of its
last 100 training episodes first reaches 300, or at ``--max-minutes``; ours also stops at its
preset's ``total_steps`` (its learning rates may anneal over them). Every run is repeated for
each of ``--seeds``, and the medians are compared.

    python benchmarks/solve_time.py [--max-minutes 40] [--seeds 0 1 2]
        [--sb3-envs PlanarBiped-v0 BipedalWalker-v3]

The last lines are the ratios of the median times to 300 (SB3 / ours), per SB3 env.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import statistics
import sys
import tempfile
import time
from collections import deque
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from agents.config import get_preset  # noqa: E402
from benchmarks.sb3_zoo import zoo_ppo  # noqa: E402

TARGET, WINDOW = 300.0, 100


class _Solved(Exception):
    """Raised from the training hook to stop at the target."""


def ours(env_id: str, preset: str, max_minutes: float, seed: int) -> tuple[float, int]:
    """(seconds, env steps) until the last 100 episodes average TARGET; inf if not reached."""
    from agents.train import train

    # The preset's own length (its learning rates may anneal over it); stop early at 300.
    cfg = get_preset(preset).replace(env_id=env_id, seed=seed)
    start, reached = time.perf_counter(), {}

    def on_update(row: dict) -> None:
        if row["recent_mean_return"] >= TARGET:
            reached.update(seconds=time.perf_counter() - start, steps=int(row["global_step"]))
            raise _Solved
        if time.perf_counter() - start > 60 * max_minutes:
            raise _Solved

    with tempfile.TemporaryDirectory() as tmp, contextlib.suppress(_Solved):
        train(cfg, Path(tmp) / "run", progress=False, log=lambda _: None, on_update=on_update)
    return reached.get("seconds", math.inf), reached.get("steps", 0)


def sb3(env_id: str, max_minutes: float, seed: int) -> tuple[float, int]:
    from stable_baselines3.common.callbacks import BaseCallback

    model, venv = zoo_ppo(env_id, seed)
    returns: deque[float] = deque(maxlen=WINDOW)
    start, reached = time.perf_counter(), {}

    class StopAtTarget(BaseCallback):
        def _on_step(self) -> bool:
            for info in self.locals["infos"]:
                if "episode" in info:  # SB3's Monitor: the raw, unnormalized return
                    returns.append(info["episode"]["r"])
            if len(returns) == WINDOW and sum(returns) / WINDOW >= TARGET:
                reached.update(seconds=time.perf_counter() - start, steps=self.num_timesteps)
                return False
            return time.perf_counter() - start < 60 * max_minutes

    model.learn(total_timesteps=10**9, callback=StopAtTarget())
    venv.close()
    return reached.get("seconds", math.inf), reached.get("steps", 0)


def _median(times: list[float], cap_s: float) -> float:
    """The median, with runs that did not reach 300 counted at the cap; inf if the median
    itself is one of those (then the cap is only a lower bound)."""
    median = statistics.median([min(t, cap_s) for t in times])
    return math.inf if median >= cap_s else median


def _ratio(theirs: float, ours_s: float, cap_s: float) -> str:
    if math.isinf(theirs) and math.isfinite(ours_s):
        return f"> {cap_s / ours_s:.2f}x (SB3's median did not reach it within the cap)"
    if math.isinf(ours_s):
        return "undefined (our median did not reach it within the cap)"
    return f"{theirs / ours_s:.2f}x"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="PlanarBiped-v0")
    parser.add_argument("--preset", default="solve")
    parser.add_argument("--sb3-envs", nargs="+", default=["PlanarBiped-v0"])
    parser.add_argument("--max-minutes", type=float, default=40.0, help="cap for each run")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    args = parser.parse_args()
    ours_times = []
    for seed in args.seeds:
        seconds, steps = ours(args.env, args.preset, args.max_minutes, seed)
        ours_times.append(seconds)
        print(f"ours ({args.preset} preset) on {args.env}, seed {seed}: {seconds / 60:.1f} min, "
              f"{steps} steps", flush=True)  # fmt: skip
    theirs = {}
    for env_id in args.sb3_envs:
        times = []
        for seed in args.seeds:
            seconds, steps = sb3(env_id, args.max_minutes, seed)
            times.append(seconds)
            print(f"SB3 PPO (RL Zoo) on {env_id}, seed {seed}: {seconds / 60:.1f} min, "
                  f"{steps} steps", flush=True)  # fmt: skip
        theirs[env_id] = _median(times, 60 * args.max_minutes)
    ours_median = _median(ours_times, 60 * args.max_minutes)
    print(f"median time to a 100-episode average of {TARGET:.0f}: ours {ours_median / 60:.1f} min")
    for env_id, median in theirs.items():
        ratio = _ratio(median, ours_median, 60 * args.max_minutes)
        print(f"SB3 / ours, SB3 on {env_id}: {ratio}")


if __name__ == "__main__":
    main()
