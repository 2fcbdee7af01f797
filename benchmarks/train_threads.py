"""Which thread counts train fastest here: the preset's whole training loop (rollout and
update) at each (env threads, torch threads) pair of 1 and every core, and at what a preset
picks by itself (``agents.threads.pick_threads``: 0 and 0), one after the other in one run;
each pair with the rollouts' inference on ``agents.threads.INFERENCE_TORCH_THREADS`` (as the
training loop does since 2026-12-24) and on the run's torch threads (as before).

    python -m benchmarks.train_threads [--preset solve] [--env PlanarBiped-v1] [--steps 131072]
        [--rounds 2] [--init-from WALKER]

``--init-from`` (a walker's name or run directory) times the walking phase of a run: a fresh
walker falls within a few dozen steps, so its episodes, resets and contacts are not those of
the millions of steps after it learns to walk.

Prints env steps per second of each pair per round, each pair's median, the picked pair's
rate against the fastest pair's (the picking rule's target: >= 0.95), and each pair's rate
with the rollouts on one thread against on the run's.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

from agents import threads
from agents.config import Config, get_preset
from agents.threads import INFERENCE_TORCH_THREADS, available_cpus, pick_threads


def rate(cfg: Config, inference_threads: int) -> float:
    """Env steps per second of one training, its rollouts' inference on ``inference_threads``
    torch threads (the training loop's constant, set for this run and put back)."""
    from agents.train import train

    threads.INFERENCE_TORCH_THREADS = inference_threads
    try:
        with tempfile.TemporaryDirectory() as tmp:
            summary = train(cfg, Path(tmp) / "run", progress=False, log=lambda _msg: None)
    finally:
        threads.INFERENCE_TORCH_THREADS = INFERENCE_TORCH_THREADS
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
    env, learner, _ = pick_threads(0, 0, base.num_envs)
    # (env threads, torch threads, the rollouts' torch threads): one, and the run's (as before).
    runs = [(e, t, i) for e, t in pairs for i in sorted({INFERENCE_TORCH_THREADS, t or learner})]
    rates: dict[tuple[int, int, int], list[float]] = {run: [] for run in runs}
    origin = f", from {args.init_from}" if args.init_from else ""
    print(
        f"{cores} cores, {args.preset} preset on {args.env}, {args.steps} steps a training" + origin
    )

    def pair_label(e: int, t: int) -> str:
        return "picked" if e == 0 else f"env {e}, torch {t}"

    def label(e: int, t: int, i: int) -> str:
        return f"{pair_label(e, t)}, rollouts {i}"

    for k in range(args.rounds):
        for run in runs:
            e, t, i = run
            rates[run].append(rate(base.replace(env_threads=e, torch_threads=t), i))
            print(f"round {k + 1}: {label(*run):29s} {rates[run][-1]:8.0f}", flush=True)
    medians = {run: statistics.median(v) for run, v in rates.items()}
    for run, value in medians.items():
        print(f"median {label(*run)}: {value:8.0f} env steps/s")
    picked = (0, 0, INFERENCE_TORCH_THREADS)
    # The fastest of every run, the rollouts on the run's threads included (no flag sets them).
    fastest = max((v, run) for run, v in medians.items() if run[0] != 0)
    print(
        f"picked (env {env}, torch {learner}, rollouts {INFERENCE_TORCH_THREADS}) / fastest "
        f"({label(*fastest[1])}): {medians[picked] / fastest[0]:.2f}x (target >= 0.95)"
    )
    for e, t in pairs:
        run_threads = t or learner
        if run_threads != INFERENCE_TORCH_THREADS:
            one = medians[(e, t, INFERENCE_TORCH_THREADS)]
            print(
                f"{pair_label(e, t)}: rollouts on "
                f"{INFERENCE_TORCH_THREADS} / on {run_threads} torch threads: "
                f"{one / medians[(e, t, run_threads)]:.2f}x"
            )


if __name__ == "__main__":
    main()
