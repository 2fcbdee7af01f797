"""What Box2D's landing (the v2 candidate, ``toi_landing=True``) costs: its env steps a second
against PlanarBiped-v1's, single env and native vector env, in one run, with the ratios.

The candidate adds four knee dofs, four equality rows, two probe geoms' contacts and the
compiled ``mjcb_passive`` callback at every substep. Each configuration is measured ``--rounds``
times in turn (v1, candidate, v1, ...), and each ratio is the median of the per-round ratios.

    python -m benchmarks.landing_cost [--steps 8000] [--sizes 32 128] [--threads 2] [--rounds 3]
"""

from __future__ import annotations

import argparse
import statistics

from bipedal_mj.registration import DEFAULT_ID, V2_KWARGS
from bipedal_mj.throughput import NATIVE, single_env, vector_env


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=8000)
    parser.add_argument("--sizes", type=int, nargs="+", default=[32, 128])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    variants = {"v1": {}, "candidate": dict(V2_KWARGS)}
    ratios: dict[str, list[float]] = {}
    for round_ in range(args.rounds):
        rates: dict[str, dict[str, float]] = {name: {} for name in variants}
        for name, kwargs in variants.items():
            rates[name]["single"] = single_env(DEFAULT_ID, args.steps // 4, **kwargs)[0]
            for n in args.sizes:
                vector = {"nthread": args.threads, **kwargs}
                rates[name][f"N={n}"] = vector_env(DEFAULT_ID, n, NATIVE, vector, args.steps)[0]
        for config in rates["v1"]:
            v1, candidate = rates["v1"][config], rates["candidate"][config]
            ratios.setdefault(config, []).append(candidate / v1)
            line = f"round {round_ + 1}, {config}: v1 {v1:,.0f} steps/s, candidate "
            line += f"{candidate:,.0f} steps/s, candidate / v1 {candidate / v1:.3f}"
            print(line, flush=True)
    print()
    for config, values in ratios.items():
        listed = ", ".join(f"{v:.3f}" for v in values)
        print(f"{config}: candidate / v1 = {statistics.median(values):.3f} (rounds: {listed})")


if __name__ == "__main__":
    main()
