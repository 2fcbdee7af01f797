"""Tabulate the states Box2D's BipedalWalker-v3 starts from, for PlanarBiped's resets.

Box2D spawns the legs 2*|LEG_DOWN| below their hip anchors with straight knees (outside the knee
range) and its position solver snaps them together over the step inside reset() and the first
step() after it, while the hull's random push acts; only from then on do the joints' angles move
at their speeds. PlanarBiped starts from that settled state (Box2D's after reset and one step of
zero action) instead of replaying the snap: the settled state is tabulated against the push over
many seeds (the snap is not linear in it) and written to envs/box2d_start_state.json.

PlanarBiped-v2, whose knees can come apart, starts one step earlier, where Box2D's reset()
returns: the hips are on by then, the knees still 0.2 apart (``box2d_knee_gaps``), and the
first step's snap is v2's own. That table, with the knees' gaps, goes to
envs/box2d_reset_state.json.

    python -m tools.fit_start_state [--seeds 400]
"""

from __future__ import annotations

import argparse
import json

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding

from bipedal_mj.start_state import RESET_STATE_FILE, START_STATE_FILE
from bipedal_mj.terrain import draw_reset
from comparison.trajectories import box2d_knee_gaps, box2d_state


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=400)
    args = parser.parse_args()
    env = gym.make("BipedalWalker-v3").unwrapped
    pushes, reset_states, settled_states = [], [], []
    for seed in range(args.seeds):
        env.reset(seed=seed)
        pushes.append(draw_reset(seeding.np_random(seed)[0])[1])
        qpos, qvel = box2d_state(env)
        gaps, gap_speeds = box2d_knee_gaps(env)
        reset_states.append(np.concatenate([qpos, qvel, gaps, gap_speeds]))
        env.step(np.zeros(4))
        settled_states.append(np.concatenate(box2d_state(env)))
    order = np.argsort(pushes)
    push = np.array(pushes)[order]
    nq = len(qpos)
    settled, reset = np.array(settled_states)[order], np.array(reset_states)[order]
    tables = {
        START_STATE_FILE: {"qpos": settled[:, :nq], "qvel": settled[:, nq:]},
        RESET_STATE_FILE: {
            "qpos": reset[:, :nq], "qvel": reset[:, nq : 2 * nq],
            "knee_gaps": reset[:, 2 * nq : 2 * nq + 4], "knee_gap_speeds": reset[:, 2 * nq + 4 :],
        },
    }  # fmt: skip
    for path, table in tables.items():
        table = {"push": push.tolist()} | {k: v.tolist() for k, v in table.items()}
        path.write_text(json.dumps(table) + "\n")
        print(f"wrote {path}: {len(push)} pushes in [{push[0]:.3f}, {push[-1]:.3f}]")


if __name__ == "__main__":
    main()
