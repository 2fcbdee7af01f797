"""Training throughput: our PPO vs Stable-Baselines3 PPO (RL Zoo settings), in one run.

Both train on the same env for about ``--steps`` env steps, rollout and update included
(model construction excluded), in one process one after the other. Ours runs each preset of
``--presets``: ``solve`` (the shipped walker's: 32 envs, batch 4096, 8 minibatches x 10 epochs)
and ``seed`` (the study's table: 16 envs, batch 1024, 4 minibatches x 10 epochs, twice the
gradient steps per env step).  SB3 uses RL Zoo's
BipedalWalker-v3 hyperparameters: 32 envs (DummyVecEnv), n_steps 2048, batch 64, 10 epochs,
gamma 0.999, GAE lambda 0.95, ent_coef 0.001, lr 2.5e-4, clip 0.18, VecNormalize obs+reward.
Its update size is 32 * 2048 = 65536 steps, so ``--steps`` is rounded up to a multiple of
that for SB3 (one full rollout + update at least).  SB3 keeps torch's default thread count;
ours uses its config's ``torch_threads`` (the presets: every core) and steps a native vector
env (PlanarBiped-v1's) on ``--env-threads`` (2) threads.

    python -m benchmarks.train_speed [--env PlanarBiped-v1] [--steps 65536] [--presets solve seed]
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path

from agents.config import Config, get_preset
from agents.vecenv import check_env_id
from benchmarks.sb3_zoo import N_ENVS as SB3_N_ENVS
from benchmarks.sb3_zoo import N_STEPS as SB3_N_STEPS
from benchmarks.sb3_zoo import zoo_ppo


def ours(preset: Config, env_id: str, steps: int, env_threads: int) -> float:
    from agents.train import train

    cfg = preset.replace(  # the training loop alone: no validation episodes
        env_id=env_id, total_steps=steps, checkpoint_every=1e9, env_threads=env_threads,
        validate_every=0,
    )  # fmt: skip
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
    p.add_argument("--env", default=Config.env_id)
    p.add_argument("--steps", type=int, default=SB3_N_ENVS * SB3_N_STEPS)
    p.add_argument(
        "--env-threads", type=int, default=2, help="threads stepping our native vector env"
    )
    p.add_argument("--presets", nargs="+", default=["solve", "study"], help="our presets to run")
    args = p.parse_args()
    if args.steps <= 0:
        p.error("--steps must be positive")
    try:
        check_env_id(args.env)
    except Exception as exc:  # clear message instead of a traceback
        p.error(str(exc))
    try:
        presets = {name: get_preset(name) for name in args.presets}
    except Exception as exc:
        p.error(str(exc))
    rates = {}
    for name, cfg in presets.items():
        rates[name] = ours(cfg, args.env, args.steps, args.env_threads)
        print(
            f"ours (PPO, {name} preset, {cfg.num_envs} envs, batch {cfg.batch_size}): "
            f"{rates[name]:8.0f} env steps/s",
            flush=True,
        )
    sb3_sps = sb3(args.env, args.steps)
    print(f"SB3 PPO (RL Zoo BipedalWalker-v3 settings): {sb3_sps:8.0f} env steps/s")
    for name, rate in rates.items():
        print(f"ratio ours ({name} preset) / SB3 on {args.env}: {rate / sb3_sps:.2f}x")


if __name__ == "__main__":
    main()
