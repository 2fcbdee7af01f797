"""What would make MuJoCo's step cheaper, and what would each lever cost in fidelity?

The native vector env's speed against envpool's C++ Box2D is bounded by its MuJoCo calls
alone (``benchmarks/env_speed.py`` prints "its floor alone / envpool"). Each lever below is a
copy of ``envs/planar_biped.xml`` with one change, stepped through the env's ``xml_file`` and
``frame_skip`` keywords, and not refitted. For each: the time of its MuJoCo calls per env step
(native vector env, N walkers on one thread, uniform random actions; the median over rounds,
each round measuring every lever in turn) relative to the model as it is, its mean contact
count at a control step's end, and Gymnasium's heuristic walker against Box2D's over seeds
0-299 (Box2D in a fresh env per seed): Welch's t of return, distance and speed and the
two-proportion z of the fall rate, MuJoCo minus Box2D. The fidelity checks ask |t| and |z| <= 2
(the speed is the known gap).

    python scripts/step_levers.py [--rounds 3] [--steps 20000] [--envs 32] [--seeds 300]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np

from bipedal_mj.model import model_path
from bipedal_mj.physics import FRAME_SKIP
from bipedal_mj.registration import LATEST_ID
from comparison.controllers import box2d_in_fresh_envs, run_episode
from comparison.stats import two_proportion_z, welch_t
from comparison.throughput import NATIVE, vector_env

LOWER_LEG = '<geom name="lower_leg_{k}" class="lower_leg" material="leg_{k}"/>'
# The lower leg's box stays for looks; a capsule of Box2D's polygon radius (0.01) along its
# bottom edge collides instead, so a flat foot makes 2 contact points where the box makes 4.
CAPSULE_SOLE = (
    '<geom name="lower_leg_{k}_look" class="lower_leg" material="leg_{k}" contype="0"/>'
    '<geom name="lower_leg_{k}" type="capsule" size="0.01" mass="0"'
    ' fromto="-0.096667 0 -1.123333 0.096667 0 -1.123333"/>'
)


@dataclass(frozen=True)
class Lever:
    name: str
    edit: Callable[[str], str]  # of the model's XML
    frame_skip: int = FRAME_SKIP
    walks: bool = True  # False: the env's readouts break, so only its cost means anything


def capsule_soles(xml: str) -> str:
    for k in (1, 2):
        assert LOWER_LEG.format(k=k) in xml
        xml = xml.replace(LOWER_LEG.format(k=k), CAPSULE_SOLE.format(k=k))
    return xml


def replace(old: str, new: str) -> Callable[[str], str]:
    def edit(xml: str) -> str:
        assert xml.count(old) == 1, old
        return xml.replace(old, new)

    return edit


LEVERS = [
    Lever("the model as it is (PlanarBiped-v1)", lambda xml: xml),
    Lever("three substeps", lambda xml: xml, frame_skip=3),
    Lever("capsule soles (2 contact points a foot)", capsule_soles),
    Lever("no contact margin", replace('margin="0.01682"', 'margin="0"')),
    Lever(
        "sensors off (the cost's bound for any contact bookkeeping; flags and falls break)",
        replace('cone="pyramidal"/>', 'cone="pyramidal"><flag sensor="disable"/></option>'),
        walks=False,
    ),
]


def mean_contacts(kwargs: dict, steps: int = 2000) -> float:
    """Contacts at the end of a control step, over a walk of uniform random actions."""
    env = gym.make(LATEST_ID, **kwargs)
    env.reset(seed=0)
    physics, rng, counts = env.unwrapped.physics, np.random.default_rng(0), []
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(rng.uniform(-1, 1, 4))
        data = physics.data(0)
        mujoco.mj_forward(physics.model, data)
        counts.append(data.ncon)
        if terminated or truncated:
            env.reset()
    return float(np.mean(counts))


def versus_box2d(box2d: list, mujoco_eps: list) -> str:
    def t(field: str) -> float:
        return welch_t(
            np.array([getattr(e, field) for e in box2d]),
            np.array([getattr(e, field) for e in mujoco_eps]),
        )

    falls_m, falls_b = sum(e.fallen for e in mujoco_eps), sum(e.fallen for e in box2d)
    z = two_proportion_z(falls_b, len(box2d), falls_m, len(mujoco_eps))
    rate, speed = falls_m / len(mujoco_eps), np.mean([e.speed for e in mujoco_eps])
    return (
        f"return t {t('ret'):+.2f}, distance t {t('distance'):+.2f}, "
        f"falls {rate:.2f} z {z:+.2f}, speed {speed:.2f} m/s t {t('speed'):+.1f}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--steps", type=int, default=20000, help="env steps per floor measurement")
    parser.add_argument("--envs", type=int, default=32)
    parser.add_argument("--seeds", type=int, default=300, help="heuristic seeds 0..N-1")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        kwargs = []
        for k, lever in enumerate(LEVERS):
            path = Path(tmp) / f"lever_{k}.xml"
            path.write_text(lever.edit(model_path().read_text()))
            kwargs.append({"xml_file": str(path), "frame_skip": lever.frame_skip})
        floors: list[list[float]] = [[] for _ in LEVERS]
        for _ in range(args.rounds):
            for k, kw in enumerate(kwargs):
                _, floor = vector_env(LATEST_ID, args.envs, NATIVE, kw | {"nthread": 1}, args.steps)
                floors[k].append(1e6 / floor)  # us of MuJoCo calls per env step
        base = statistics.median(floors[0])
        print(f"MuJoCo calls per env step, N={args.envs} on 1 thread (median of {args.rounds})")
        for lever, kw, cost in zip(LEVERS, kwargs, floors, strict=True):
            median = statistics.median(cost)
            print(
                f"- {lever.name}: {median:.1f} us ({median / base - 1:+.0%}), "
                f"{mean_contacts(kw):.2f} contacts at a step's end",
                flush=True,
            )
        seeds = list(range(args.seeds))
        box2d = box2d_in_fresh_envs(seeds)
        print(f"Heuristic walker, seeds 0-{args.seeds - 1}, MuJoCo minus Box2D")
        for lever, kw in zip(LEVERS, kwargs, strict=True):
            if not lever.walks:
                continue
            env = gym.make(LATEST_ID, **kw)
            episodes = [run_episode(env, "heuristic", s) for s in seeds]
            print(f"- {lever.name}: {versus_box2d(box2d, episodes)}", flush=True)


if __name__ == "__main__":
    main()
