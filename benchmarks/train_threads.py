"""Which thread counts train fastest here: the preset's whole training loop (rollout and
update) at each (env threads, torch threads) pair of 1 and every core, and at what a preset
picks by itself (``agents.threads.pick_threads``: 0 and 0), one after the other in one run.

    python -m benchmarks.train_threads [--preset solve] [--env PlanarBiped-v1] [--steps 131072]
        [--rounds 2] [--init-from WALKER]

``--init-from`` (a walker's name or run directory) times the walking phase of a run: a fresh
walker falls within a few dozen steps, so its episodes, resets and contacts are not those of
the millions of steps after it learns to walk.

Prints env steps per second of each pair per round, each pair's median, and the picked pair's
rate against the fastest pair's (the picking rule's target: >= 0.95).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

from agents.config import Config, get_preset
from agents.threads import available_cpus, pick_threads


def rate(cfg: Config) -> float:
    from agents.train import train

    with tempfile.TemporaryDirectory() as tmp:
        summary = train(cfg, Path(tmp) / "run", progress=False, log=lambda _msg: None)
    return summary["global_step"] / summary["train_seconds"]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--preset", default="solve")
    p.add_argument("--env", default=Config.env_id)
    p.add_argument("--steps", type=int, default=131072)
    p.add_argument("--rounds", type=int, default=2)
    p.add_argument("--init-from", help="a walker to start from (name or run directory)")
    args = p.parse_args()
    cores = available_cpus()
    base = get_preset(args.preset).replace(  # the training loop alone: no validation episodes
        env_id=args.env, total_steps=args.steps, checkpoint_every=1e9, validate_every=0,
        init_from=args.init_from,
    )  # fmt: skip
    pairs = sorted({(e, t) for e in (1, cores) for t in (1, cores)}) + [(0, 0)]
    rates: dict[tuple[int, int], list[float]] = {pair: [] for pair in pairs}
    origin = f", from {args.init_from}" if args.init_from else ""
    print(
        f"{cores} cores, {args.preset} preset on {args.env}, {args.steps} steps a training" + origin
    )
    for k in range(args.rounds):
        for env_threads, torch_threads in pairs:
            cfg = base.replace(env_threads=env_threads, torch_threads=torch_threads)
            rates[(env_threads, torch_threads)].append(rate(cfg))
            label = "picked" if env_threads == 0 else f"env {env_threads}, torch {torch_threads}"
            print(f"round {k + 1}: {label:18s} {rates[(env_threads, torch_threads)][-1]:8.0f}")
    medians = {pair: statistics.median(v) for pair, v in rates.items()}
    env, torch, _ = pick_threads(0, 0, base.num_envs)
    for (e, t), value in medians.items():
        print(
            f"median env {e}, torch {t}: {value:8.0f} env steps/s" + (" (picked)" if e == 0 else "")
        )
    fastest = max((v, pair) for pair, v in medians.items() if pair != (0, 0))
    print(
        f"picked (env {env}, torch {torch}) / fastest (env {fastest[1][0]}, torch "
        f"{fastest[1][1]}): {medians[(0, 0)] / fastest[0]:.2f}x (target >= 0.95)"
    )


if __name__ == "__main__":
    main()
