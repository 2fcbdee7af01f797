"""Environment throughput: PlanarBiped against Box2D's BipedalWalker-v3, in one run.

Every configuration steps the same uniform random actions and resets finished episodes, so
resets are part of the cost:

- BipedalWalker-v3: single env, Gymnasium's sync and async vector envs, and envpool's C++ port
  of it batched on the same threads as ours (skipped, with the reason, where envpool is missing);
- PlanarBiped (``--env``, default PlanarBiped-v1; several ids, such as ``PlanarBiped-v0
  PlanarBiped-v1`` for what the four substeps bought, are measured in turn within each round):
  single env, Gymnasium's sync vector env, the native vector env
  (``gymnasium.make_vec``'s default for it; one and two stepping threads);
- the floor: an env's MuJoCo substeps alone, in C: the time its own ``mujoco.batch`` rollout
  calls took during the same run, so the same steps of the same walkers (the resets'
  ``forward`` calls are not counted); for the single env and the native vector env.

    python -m benchmarks.env_speed [--env PlanarBiped-v1 ...] [--sizes 1 8 32 128] [--steps 4000]
        [--rounds 1] [--no-async] [--randomize] [--chart PNG]

The last lines are the ratios: single env against Box2D's (target >= 1.5) and against its
floor (target <= 1.5); the native vector env against envpool at the same N and threads
(target >= 1.4), its floor alone against envpool, against Box2D's single env, and against its
floor (target <= 1.3); with ``--randomize``, the native vector env with every domain-randomization
knob on (``bipedal_mj.domain.STUDY_RANGES``) against it plain (target >= 0.9). With ``--rounds R``
everything is measured R times in turn and each ratio is the median of its R per-round values
(each listed).
"""

from __future__ import annotations

import argparse
import itertools
import os
import platform
import statistics

from bipedal_mj.domain import STUDY_RANGES
from bipedal_mj.registration import DEFAULT_ID
from bipedal_mj.throughput import NATIVE, SAME_STEP, envpool_env, single_env, vector_env


def draw_chart(path: str, curves: dict[str, dict[int, float]], singles: dict[str, float]) -> None:
    """Steps per second against the number of envs, one line per configuration."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 5))
    for label, rates in curves.items():
        sizes = sorted(rates)
        style = ":" if "MuJoCo floor" in label else "-"
        ax.plot(sizes, [rates[n] for n in sizes], style, marker="o", label=label)
    for (label, rate), color in zip(singles.items(), itertools.cycle(("black", "gray", "silver"))):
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
    print(row.format("BipedalWalker-v3 single", box2d))
    singles = {"BipedalWalker-v3 single": box2d}
    ratios = {}
    for env in args.env:
        ours, single_floor = single_env(env, args.steps)
        print(row.format(f"{env} single", ours))
        print(row.format(f"  MuJoCo floor, {env} single", single_floor))
        singles[f"{env} single"] = ours
        ratios[f"{env} single env / Box2D single (target >= 1.5)"] = ours / box2d
        ratios[f"{env} single env floor / single env (target <= 1.5)"] = single_floor / ours
    configs = [  # label, env id, vectorization mode, make_vec keyword arguments
        ("BipedalWalker-v3 sync", "BipedalWalker-v3", "sync", {}),
        ("BipedalWalker-v3 async", "BipedalWalker-v3", "async", {}),
    ]
    for env in args.env:
        configs += [
            (f"{env} sync", env, "sync", {"vector_kwargs": SAME_STEP}),
            (f"{env} native, 1 thread", env, NATIVE, {"nthread": 1}),
            (f"{env} native, 2 threads", env, NATIVE, {"nthread": 2}),
        ]
        if args.randomize:
            configs += [
                (
                    f"{env} native randomized, {t} thread(s)",
                    env,
                    NATIVE,
                    {"nthread": t} | STUDY_RANGES,
                )
                for t in (1, 2)
            ]
    native, pools = {}, {}  # native: (rate, its floor) by (env, N, threads)
    randomized = {}  # the native env's rate with every domain knob on, by (env, N, threads)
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
            if mode == NATIVE and "randomized" in label:
                randomized[(env_id, n, kwargs["nthread"])] = rate
            elif mode == NATIVE:
                threads = kwargs["nthread"]
                print(row.format(f"  MuJoCo floor N={n}, {threads} thread(s)", floor))
                curves.setdefault(f"{env_id} MuJoCo floor, {threads} thread(s)", {})[n] = floor
                native[(env_id, n, threads)] = rate, floor
    for (env, n, threads), rate in randomized.items():
        which = f"{env} native N={n}, {threads} thread(s)"
        ratios[f"{which}: randomized / plain (target >= 0.9)"] = rate / native[(env, n, threads)][0]
    for (env, n, threads), (rate, floor) in native.items():
        which = f"{env} native N={n}, {threads} thread(s)"
        if (n, threads) in pools:
            ratios[f"{which} / envpool (same N, threads) (target >= 1.4)"] = (
                rate / pools[(n, threads)]
            )
            ratios[f"{which}: its floor alone / envpool"] = floor / pools[(n, threads)]
        ratios[f"{which} / Box2D single"] = rate / box2d
        ratios[f"{which}: floor / native (target <= 1.3)"] = floor / rate
    return ratios, curves, singles


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", nargs="+", default=[DEFAULT_ID], help="our env ids, in turn")
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 8, 32, 128])
    parser.add_argument("--steps", type=int, default=4000, help="env steps per measurement")
    parser.add_argument("--rounds", type=int, default=1, help="measure everything this often")
    parser.add_argument("--no-async", action="store_true", help="skip Box2D's async vector env")
    parser.add_argument(
        "--randomize", action="store_true",
        help="also the native vector env with every domain-randomization knob on",
    )  # fmt: skip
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
