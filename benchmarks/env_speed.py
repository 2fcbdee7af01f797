"""Environment throughput: PlanarBiped against Box2D's BipedalWalker-v3, in one run.

Every configuration steps the same uniform random actions and resets finished episodes, so
resets are part of the cost:

- BipedalWalker-v3: single env, Gymnasium's sync and async vector envs, and envpool's C++ port
  of it batched on the same threads as ours (skipped, with the reason, where envpool is missing);
- PlanarBiped (``--env``, default PlanarBiped-v1; PlanarBiped-v0 for the five-substep model):
  single env, Gymnasium's sync vector env, the native vector env
  (``gymnasium.make_vec``'s default for it; one and two stepping threads);
- the floor: an env's MuJoCo substeps alone, in C: the time its own ``mujoco.batch`` rollout
  calls took during the same run, so the same steps of the same walkers (the resets'
  ``forward`` calls are not counted); for the single env and the native vector env.

    python benchmarks/env_speed.py [--env PlanarBiped-v1] [--sizes 1 8 32 128] [--steps 4000]
        [--rounds 1] [--no-async] [--chart PNG]

The last lines are the ratios: single env against Box2D's (target >= 1.5) and against its
floor (target <= 1.5); the native vector env against envpool at the same N and threads
(target >= 1.4), its floor alone against envpool, against Box2D's single env, and against its
floor (target <= 1.3). With ``--rounds R`` everything is measured R times in turn and each
ratio is the median of its R per-round values (each listed).
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics

from bipedal_mj.registration import LATEST_ID
from comparison.throughput import NATIVE, SAME_STEP, envpool_env, single_env, vector_env


def draw_chart(path: str, curves: dict[str, dict[int, float]], singles: dict[str, float]) -> None:
    """Steps per second against the number of envs, one line per configuration."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 5))
    for label, rates in curves.items():
        sizes = sorted(rates)
        style = ":" if label.startswith("MuJoCo floor") else "-"
        ax.plot(sizes, [rates[n] for n in sizes], style, marker="o", label=label)
    for (label, rate), color in zip(singles.items(), ("black", "gray"), strict=True):
        ax.axhline(rate, color=color, ls="--", lw=1, label=label)
    ax.set_xscale("log", base=2)
    ax.set_xlabel("number of envs N")
    ax.set_ylabel("env steps per second")
    ax.set_title("random actions, resets included, 2 cores")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def measure(args: argparse.Namespace, row: str) -> tuple[dict, dict, dict]:
    """One round: every configuration once, printed as it is measured. Returns the ratios by
    name, the rates by chart line (label -> N -> steps per second) and the single envs' rates."""
    box2d, _ = single_env("BipedalWalker-v3", args.steps)
    ours, single_floor = single_env(args.env, args.steps)
    print(row.format("BipedalWalker-v3 single", box2d))
    print(row.format(f"{args.env} single", ours))
    print(row.format("  MuJoCo floor, single", single_floor))
    configs = [  # label, env id, vectorization mode, make_vec keyword arguments
        ("BipedalWalker-v3 sync", "BipedalWalker-v3", "sync", {}),
        ("BipedalWalker-v3 async", "BipedalWalker-v3", "async", {}),
        (f"{args.env} sync", args.env, "sync", {"vector_kwargs": SAME_STEP}),
        (f"{args.env} native, 1 thread", args.env, NATIVE, {"nthread": 1}),
        (f"{args.env} native, 2 threads", args.env, NATIVE, {"nthread": 2}),
    ]  # fmt: skip
    native, floors, pools = {}, {}, {}
    curves: dict[str, dict[int, float]] = {}
    for n in args.sizes:
        for threads in (1, 2):
            pool = envpool_env(n, threads, args.steps)
            if isinstance(pool, str):
                print(f"envpool BipedalWalker-v3 N={n}: skipped, {pool}")
                continue
            pools[(n, threads)] = pool
            print(row.format(f"envpool BipedalWalker-v3, {threads} thread(s) N={n}", pool))
            curves.setdefault(f"envpool BipedalWalker-v3, {threads} thread(s)", {})[n] = pool
        for label, env_id, mode, kwargs in configs:
            if mode == "async" and (args.no_async or n > 32):
                continue  # one process per env: 128 of them on 2 cores measure the OS
            rate, floor = vector_env(env_id, n, mode, kwargs, args.steps)
            print(row.format(f"{label} N={n}", rate))
            curves.setdefault(label, {})[n] = rate
            if mode == NATIVE:
                threads = kwargs["nthread"]
                floors[(n, threads)] = floor
                print(row.format(f"  MuJoCo floor N={n}, {threads} thread(s)", floor))
                curves.setdefault(f"MuJoCo floor, {threads} thread(s)", {})[n] = floor
                native[(n, threads)] = rate
    ratios = {
        "single env / Box2D single (target >= 1.5)": ours / box2d,
        "single env floor / single env (target <= 1.5)": single_floor / ours,
    }
    for (n, threads), rate in sorted(native.items()):
        if (n, threads) in pools:
            key = f"native N={n}, {threads} thread(s) / envpool (same N, threads) (target >= 1.4)"
            ratios[key] = rate / pools[(n, threads)]
            key = f"native N={n}, {threads} thread(s): its floor alone / envpool"
            ratios[key] = floors[(n, threads)] / pools[(n, threads)]
    for (n, threads), rate in sorted(native.items()):
        ratios[f"native N={n}, {threads} thread(s) / Box2D single"] = rate / box2d
        key = f"native N={n}, {threads} thread(s): floor / native (target <= 1.3)"
        ratios[key] = floors[(n, threads)] / rate
    singles = {"BipedalWalker-v3 single": box2d, f"{args.env} single": ours}
    return ratios, curves, singles


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default=LATEST_ID, help="our env id")
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 8, 32, 128])
    parser.add_argument("--steps", type=int, default=4000, help="env steps per measurement")
    parser.add_argument("--rounds", type=int, default=1, help="measure everything this often")
    parser.add_argument("--no-async", action="store_true", help="skip Box2D's async vector env")
    parser.add_argument("--chart", default=None, metavar="PNG", help="also draw the rates here")
    args = parser.parse_args()
    print(f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, ", end="")
    print(f"{args.steps} random-action env steps per measurement; env steps per second:")
    row = "{:34s} {:>10.0f}"
    rounds = []
    for k in range(args.rounds):
        if args.rounds > 1:
            print(f"round {k + 1} of {args.rounds}")
        rounds.append(measure(args, row))
    if args.chart:
        _, curves, singles = rounds[-1]
        draw_chart(args.chart, curves, singles)
        print(f"chart: {args.chart} (the last round)")
    # On a box whose speed drifts, a ratio of two rates measured minutes apart is noise: each
    # round's ratio compares rates measured one after the other, and their median is reported.
    for name in rounds[0][0]:
        values = [ratios[name] for ratios, _, _ in rounds]
        each = "" if len(values) == 1 else f" (rounds: {', '.join(f'{v:.2f}' for v in values)})"
        print(f"{name}: {statistics.median(values):.2f}x{each}")


if __name__ == "__main__":
    main()
