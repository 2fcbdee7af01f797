"""What would make MuJoCo's step cheaper, and what would each lever cost in fidelity?

The native vector env's speed against envpool's C++ Box2D is bounded by its MuJoCo calls
alone (``python -m benchmarks.env_speed`` prints "its floor alone / envpool"). Each lever below
is a copy of ``envs/planar_biped.xml`` with one change, stepped through the env's ``xml_file``
and ``frame_skip`` keywords, and not refitted. For each:
- the cost of a control step's MuJoCo substeps (``mj_step``), timed from the same states for
  every lever: those the model as it is passes through under uniform random actions, with their
  tiles and motor torques (the median over rounds, each round timing every lever in turn), and
  the contacts at the end of those steps;
- Gymnasium's heuristic walker against Box2D's over seeds 0-299 (Box2D in a fresh env per
  seed): each quantity's means on both and Welch's t of return, distance and speed and the
  two-proportion z of the fall rate, MuJoCo minus Box2D (``comparison.stats.versus_box2d``, as
  the substeps study prints them). The fidelity checks ask |t| and |z| <= 2 (the speed is the
  known gap).

    python -m benchmarks.step_levers [--rounds 5] [--states 3000] [--seeds 300]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np

from bipedal_mj.model import build_model, model_path
from bipedal_mj.options import FRAME_SKIP
from bipedal_mj.physics import substep_timestep
from bipedal_mj.registration import DEFAULT_ID
from bipedal_mj.tiles import N_GROUND_TILES
from comparison.controllers import box2d_in_fresh_envs, run_episode
from comparison.stats import versus_box2d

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
        "sensors off (bounds what any other contact bookkeeping could save; flags and falls "
        "break, so it cannot walk)",
        replace('cone="pyramidal"/>', 'cone="pyramidal"><flag sensor="disable"/></option>'),
        walks=False,
    ),
]


@dataclass(frozen=True)
class State:
    """What one walker's MuJoCo step reads that is not in the model file."""

    qpos: np.ndarray
    qvel: np.ndarray
    qacc_warmstart: np.ndarray
    mocap_pos: np.ndarray
    mocap_quat: np.ndarray
    tiles: tuple[np.ndarray, np.ndarray, np.ndarray]  # the tiles' geom_size, geom_aabb, rbound
    torque_limits: np.ndarray  # the motors' tendon_frictionloss


def recorded_states(count: int) -> list[State]:
    """The states the model as it is steps from under uniform random actions (one walker)."""
    env = gym.make(DEFAULT_ID)
    env.reset(seed=0)
    physics, rng, states = env.unwrapped.physics, np.random.default_rng(0), []
    tiles, motors = tile_geoms(physics.index), physics.index.motor_tendons
    fields = [physics.batch.expand(f)[0] for f in ("geom_size", "geom_aabb", "geom_rbound")]
    frictionloss = physics.batch.expand("tendon_frictionloss")[0]
    for _ in range(count):
        _, _, terminated, truncated, _ = env.step(rng.uniform(-1, 1, 4))
        if terminated or truncated:
            env.reset()
        d = physics.data(0)
        states.append(State(
            d.qpos.copy(), d.qvel.copy(), d.qacc_warmstart.copy(), d.mocap_pos.copy(),
            d.mocap_quat.copy(), tuple(f[tiles].copy() for f in fields),
            frictionloss[motors].copy(),
        ))  # fmt: skip
    return states


def tile_geoms(index) -> np.ndarray:
    return np.r_[index.ground_tiles.geoms, index.obstacle_tiles.geoms]


def step_cost(path: Path, frame_skip: int, states: list[State]) -> tuple[float, float]:
    """Microseconds of ``frame_skip`` MuJoCo steps from each state, on average; and the mean
    contact count after them."""
    model, index = build_model(N_GROUND_TILES, 0, path)
    model.opt.timestep = substep_timestep(frame_skip)
    data, tiles = mujoco.MjData(model), tile_geoms(index)
    total, contacts = 0, 0
    for s in states:
        model.geom_size[tiles], model.geom_aabb[tiles], model.geom_rbound[tiles] = s.tiles
        model.tendon_frictionloss[index.motor_tendons] = s.torque_limits
        data.qpos[:], data.qvel[:], data.qacc_warmstart[:] = s.qpos, s.qvel, s.qacc_warmstart
        data.mocap_pos[:], data.mocap_quat[:] = s.mocap_pos, s.mocap_quat
        start = time.perf_counter_ns()
        mujoco.mj_step(model, data, frame_skip)
        total += time.perf_counter_ns() - start
        contacts += data.ncon
    return total / len(states) / 1e3, contacts / len(states)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--states", type=int, default=3000, help="recorded states to step from")
    parser.add_argument("--seeds", type=int, default=300, help="heuristic seeds 0..N-1")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        kwargs = []
        for k, lever in enumerate(LEVERS):
            path = Path(tmp) / f"lever_{k}.xml"
            path.write_text(lever.edit(model_path().read_text()))
            kwargs.append({"xml_file": str(path), "frame_skip": lever.frame_skip})
        states = recorded_states(args.states)
        costs: list[list[float]] = [[] for _ in LEVERS]
        contacts = [0.0] * len(LEVERS)
        for _ in range(args.rounds):
            for k, (lever, kw) in enumerate(zip(LEVERS, kwargs, strict=True)):
                cost, contacts[k] = step_cost(Path(kw["xml_file"]), lever.frame_skip, states)
                costs[k].append(cost)
        base = statistics.median(costs[0])
        print(f"MuJoCo steps of a control step from {len(states)} recorded states, one walker "
              f"(median of {args.rounds} rounds)")  # fmt: skip
        for lever, cost, count in zip(LEVERS, costs, contacts, strict=True):
            median = statistics.median(cost)
            print(f"- {lever.name}: {median:.1f} us ({median / base - 1:+.0%}), "
                  f"{count:.2f} contacts after it", flush=True)  # fmt: skip
        seeds = list(range(args.seeds))
        box2d = box2d_in_fresh_envs(seeds)
        print(f"Heuristic walker, seeds 0-{args.seeds - 1}, MuJoCo minus Box2D")
        for lever, kw in zip(LEVERS, kwargs, strict=True):
            if not lever.walks:
                continue
            env = gym.make(DEFAULT_ID, **kw)
            episodes = [run_episode(env, "heuristic", s) for s in seeds]
            print(f"- {lever.name}: {versus_box2d(box2d, episodes)}", flush=True)


if __name__ == "__main__":
    main()
