"""Wall-clock time to solve: our PPO on PlanarBiped-v0 against RL Zoo's PPO, one after the other.

Ours trains with ``--preset`` (default ``solve``) on ``--env`` (default PlanarBiped-v0);
Stable-Baselines3 trains with RL Zoo's BipedalWalker-v3 hyperparameters on ``--sb3-env``
(default BipedalWalker-v3, what a Box2D user runs today). Each stops when the mean return of
its last 100 training episodes first reaches 300, or at ``--max-minutes``; ours also stops at
its preset's ``total_steps`` (its learning rates may anneal over them).

    python benchmarks/solve_time.py [--max-minutes 40] [--sb3-env BipedalWalker-v3]

The last line is the ratio of the two times to 300 (SB3 / ours).
"""

from __future__ import annotations

import argparse
import contextlib
import math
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="PlanarBiped-v0")
    parser.add_argument("--preset", default="solve")
    parser.add_argument("--sb3-env", default="BipedalWalker-v3")
    parser.add_argument("--max-minutes", type=float, default=40.0, help="cap for each run")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    ours_s, ours_steps = ours(args.env, args.preset, args.max_minutes, args.seed)
    print(f"ours ({args.preset} preset) on {args.env}: {ours_s / 60:.1f} min, {ours_steps} steps")
    sb3_s, sb3_steps = sb3(args.sb3_env, args.max_minutes, args.seed)
    print(f"SB3 PPO (RL Zoo) on {args.sb3_env}: {sb3_s / 60:.1f} min, {sb3_steps} steps")
    if math.isinf(sb3_s) and math.isfinite(ours_s):
        ratio = f"> {60 * args.max_minutes / ours_s:.2f}x (SB3 did not reach it within the cap)"
    elif math.isinf(ours_s):
        ratio = "undefined (ours did not reach it within the cap)"
    else:
        ratio = f"{sb3_s / ours_s:.2f}x"
    print(f"time to a 100-episode average of {TARGET:.0f}, SB3 / ours: {ratio}")


if __name__ == "__main__":
    main()
