"""Which way of stepping many PlanarBiped worlds from Python is fastest, in one run.

All three step the same N walkers (in the states a native vector env reaches under random
actions, each with its own terrain tiles) through one control step of 5 substeps, recording
sensors after every substep as the fall check needs:

- ``mujoco.batch.Batch.rollout`` (what ``bipedal_mj.physics`` uses);
- ``mujoco.rollout.rollout`` with one model per walker and a thread pool;
- a loop of our own over one MjData per walker on a ``ThreadPoolExecutor`` (mj_step
  releases the GIL).

    python benchmarks/stepper_speed.py [--sizes 8 32 128] [--threads 1 2] [--calls 200]

Prints control steps per second for each; the last line names the fastest.
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ThreadPoolExecutor

import gymnasium as gym
import mujoco
import numpy as np
from mujoco import rollout

import bipedal_mj  # noqa: F401  (registers PlanarBiped-v0)

STATE = mujoco.mjtState.mjSTATE_INTEGRATION  # everything mj_step reads, mocap tiles included
PHYSICS = mujoco.mjtState.mjSTATE_FULLPHYSICS  # what rollout takes as its initial state
# rollout takes the rest as "controls" applied before every substep: the tiles (the model has no
# actuators since its motors became tendons to spun rotors, so CTRL is empty and the walkers here
# move under gravity and their rotors' initial speeds alone; all steppers get the same).
CONTROLS = (
    mujoco.mjtState.mjSTATE_CTRL
    | mujoco.mjtState.mjSTATE_MOCAP_POS
    | mujoco.mjtState.mjSTATE_MOCAP_QUAT
)


def walkers(n: int, nthread: int):
    """A native vector env of n walkers after 30 random steps, its per-walker models/states."""
    envs = gym.make_vec("PlanarBiped-v0", num_envs=n, nthread=nthread).unwrapped
    envs.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(30):
        envs.step(rng.uniform(-1, 1, (n, 4)))
    batch = envs.physics.batch
    models = [batch.get_model(i) for i in range(n)]
    datas = [batch.get_data(i) for i in range(n)]
    states = np.stack([_state(m, d, STATE) for m, d in zip(models, datas, strict=True)])
    return envs, models, datas, states


def _state(model: mujoco.MjModel, data: mujoco.MjData, spec: int) -> np.ndarray:
    out = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, out, spec)
    return out


def time_batch(envs, calls: int) -> float:
    physics = envs.physics
    start = time.perf_counter()
    for _ in range(calls):
        physics.batch.rollout(physics.frame_skip, record=("sensordata",))
    return calls * physics.n / (time.perf_counter() - start)


def time_rollout(models, walker_datas, nthread: int, calls: int) -> float:
    initial = np.stack([_state(m, d, PHYSICS) for m, d in zip(models, walker_datas, strict=True)])
    controls = np.stack([_state(m, d, CONTROLS) for m, d in zip(models, walker_datas, strict=True)])
    controls = np.repeat(controls[:, None, :], 5, axis=1)  # the same before each substep
    datas = [mujoco.MjData(models[0]) for _ in range(nthread)]
    n = len(models)
    start = time.perf_counter()
    for _ in range(calls):
        rollout.rollout(
            models, datas, initial, controls, control_spec=CONTROLS, nstep=5,
            persistent_pool=True,
        )  # fmt: skip
    return calls * n / (time.perf_counter() - start)


def time_threaded_loop(models, states, nthread: int, calls: int) -> float:
    datas = [mujoco.MjData(m) for m in models]
    sensors = np.zeros((len(models), 5, models[0].nsensordata))

    def step(i: int) -> None:
        model, data = models[i], datas[i]
        mujoco.mj_setState(model, data, states[i], STATE)
        for k in range(5):
            mujoco.mj_step(model, data)
            sensors[i, k] = data.sensordata

    ids = range(len(models))
    with ThreadPoolExecutor(nthread) as pool:
        start = time.perf_counter()
        for _ in range(calls):
            list(pool.map(step, ids))
        elapsed = time.perf_counter() - start
    return calls * len(models) / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[8, 32, 128])
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--calls", type=int, default=200, help="control steps per measurement")
    args = parser.parse_args()
    best = ("", 0.0)
    for n in args.sizes:
        for nthread in args.threads:
            envs, models, datas, states = walkers(n, nthread)
            calls = max(args.calls * 8 // n, 10)
            for name, rate in (
                ("mujoco.batch", time_batch(envs, calls)),
                ("mujoco.rollout", time_rollout(models, datas, nthread, calls)),
                ("threaded MjData loop", time_threaded_loop(models, states, nthread, calls)),
            ):
                print(f"N={n:4d} threads={nthread}  {name:22s} {rate:9.0f} env steps/s")
                if rate > best[1]:
                    best = (f"{name} (N={n}, {nthread} threads)", rate)
    print(f"fastest: {best[0]}, {best[1]:.0f} env steps/s")


if __name__ == "__main__":
    main()
