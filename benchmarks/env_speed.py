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
        [--no-async] [--chart PNG]

The last lines are the ratios: single env against Box2D's (target >= 1.5) and against its
floor (target <= 1.5); the native vector env against envpool at the same N and threads
(target >= 1.4), against Box2D's single env, and against its floor (target <= 1.3).
"""

from __future__ import annotations

import argparse
import os
import platform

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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="PlanarBiped-v1", help="our env id")
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 8, 32, 128])
    parser.add_argument("--steps", type=int, default=4000, help="env steps per measurement")
    parser.add_argument("--no-async", action="store_true", help="skip Box2D's async vector env")
    parser.add_argument("--chart", default=None, metavar="PNG", help="also draw the rates here")
    args = parser.parse_args()
    print(f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, ", end="")
    print(f"{args.steps} random-action env steps per measurement; env steps per second:")
    row = "{:34s} {:>10.0f}"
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
    best_native, floors, pools = {}, {}, {}
    curves: dict[str, dict[int, float]] = {}  # label -> N -> steps per second, for the chart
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
                best_native[(n, threads)] = rate
    if args.chart:
        draw_chart(
            args.chart, curves, {"BipedalWalker-v3 single": box2d, f"{args.env} single": ours}
        )
        print(f"chart: {args.chart}")
    print(f"single env / Box2D single: {ours / box2d:.2f}x (target >= 1.5)")
    print(f"single env floor / single env: {single_floor / ours:.2f}x (target <= 1.5)")
    for (n, threads), rate in sorted(best_native.items()):
        if (n, threads) in pools:
            print(f"native N={n}, {threads} thread(s) / envpool (same N, threads): "
                  f"{rate / pools[(n, threads)]:.2f}x (target >= 1.4)")  # fmt: skip
    (n, threads), rate = max(best_native.items(), key=lambda item: item[1])
    print(f"native vector env (N={n}, {threads} threads) / Box2D single: {rate / box2d:.2f}x")
    for (n, threads), rate in sorted(best_native.items()):
        floor = floors[(n, threads)] / rate
        print(f"native N={n}, {threads} thread(s): floor / native {floor:.2f}x (target <= 1.3)")


if __name__ == "__main__":
    main()
