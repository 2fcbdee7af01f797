"""Training throughput: our PPO (seed preset) vs Stable-Baselines3 PPO (RL Zoo settings).

Both train on the same env for about ``--steps`` env steps, rollout and update included
(model construction excluded), in one process one after the other.  SB3 uses RL Zoo's
BipedalWalker-v3 hyperparameters: 32 envs (DummyVecEnv), n_steps 2048, batch 64, 10 epochs,
gamma 0.999, GAE lambda 0.95, ent_coef 0.001, lr 2.5e-4, clip 0.18, VecNormalize obs+reward.
Its update size is 32 * 2048 = 65536 steps, so ``--steps`` is rounded up to a multiple of
that for SB3 (one full rollout + update at least).  SB3 keeps torch's default thread count;
ours uses its config's ``torch_threads`` (1) and steps a native vector env (PlanarBiped-v0's)
on ``--env-threads`` (2) threads.

    python benchmarks/train_speed.py [--env PlanarBiped-v0] [--steps 65536]
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from agents.config import get_preset  # noqa: E402
from agents.vecenv import check_env_id  # noqa: E402
from benchmarks.sb3_zoo import N_ENVS as SB3_N_ENVS  # noqa: E402
from benchmarks.sb3_zoo import N_STEPS as SB3_N_STEPS  # noqa: E402
from benchmarks.sb3_zoo import zoo_ppo  # noqa: E402


def ours(env_id: str, steps: int, env_threads: int) -> float:
    from agents.train import train

    cfg = get_preset("seed").replace(
        env_id=env_id, total_steps=steps, checkpoint_every=1e9, env_threads=env_threads
    )
    with tempfile.TemporaryDirectory() as tmp:
        summary = train(cfg, Path(tmp) / "run", progress=False, log=lambda _msg: None)
    return summary["global_step"] / summary["train_seconds"]


def sb3(env_id: str, steps: int) -> float:
    model, venv = zoo_ppo(env_id)
    per_update = SB3_N_ENVS * SB3_N_STEPS
    total = math.ceil(steps / per_update) * per_update
    t0 = time.perf_counter()
    model.learn(total_timesteps=total)
    elapsed = time.perf_counter() - t0
    venv.close()
    return model.num_timesteps / elapsed


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--env", default="PlanarBiped-v0")
    p.add_argument("--steps", type=int, default=SB3_N_ENVS * SB3_N_STEPS)
    p.add_argument(
        "--env-threads", type=int, default=2, help="threads stepping our native vector env"
    )
    args = p.parse_args()
    if args.steps <= 0:
        p.error("--steps must be positive")
    try:
        check_env_id(args.env)
    except Exception as exc:  # clear message instead of a traceback
        p.error(str(exc))
    ours_sps = ours(args.env, args.steps, args.env_threads)
    print(f"ours (PPO, seed preset, 16 envs, batch 1024): {ours_sps:8.0f} env steps/s", flush=True)
    sb3_sps = sb3(args.env, args.steps)
    print(f"SB3 PPO (RL Zoo BipedalWalker-v3 settings):  {sb3_sps:8.0f} env steps/s")
    print(f"ratio ours / SB3 on {args.env}: {ours_sps / sb3_sps:.2f}x")


if __name__ == "__main__":
    main()
