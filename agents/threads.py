"""How many threads a run steps its envs and runs torch on, where its config leaves it to the
machine (``env_threads`` / ``torch_threads`` of 0, the presets' default)."""

from __future__ import annotations

import math
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import torch

CGROUP_CPU_MAX = Path("/sys/fs/cgroup/cpu.max")  # cgroup v2: "<quota> <period>" or "max ..."
# Torch threads for a run's rollouts and validation episodes: their inference runs on one
# observation per env (32 rows in the solve preset), too small for a second thread to pay,
# and torch's second OpenMP thread then takes the core the env's second thread steps on. On
# the idle 2-core box the solve preset trained 1.24x as fast so (rollouts 112 against 191 ms
# an update), with the same parameters bit for bit (benchmarks/RESULTS.md, 2026-12-24).
INFERENCE_TORCH_THREADS = 1


def affinity_cpus() -> int:
    """Cores this process may run on: its affinity mask, capped by its cgroup's CPU quota (a
    container given 2 CPUs on a 64-core host sees 64 in the mask); at least 1."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        cores = os.cpu_count() or 1
    try:
        quota, period = CGROUP_CPU_MAX.read_text().split()[:2]
        if quota != "max":
            cores = min(cores, math.ceil(int(quota) / int(period)))
    except (OSError, ValueError):  # no cgroup v2 quota here
        pass
    return max(cores, 1)


def available_cpus() -> int:
    """Cores a run may use: ``OMP_NUM_THREADS`` where it is set (Ray sets it to a trial's
    CPUs), else ``affinity_cpus()``."""
    given = os.environ.get("OMP_NUM_THREADS", "")
    if given.isdigit() and int(given) > 0:
        return int(given)
    return affinity_cpus()


def pick_threads(env_threads: int, torch_threads: int, num_envs: int) -> tuple[int, int, str]:
    """(env threads, torch threads, a line saying what was picked) for a config's values, 0
    meaning "pick": every core for both, the env's stepping (at most one thread per env) and
    torch's updates, which take turns (the rollouts' inference keeps to
    ``INFERENCE_TORCH_THREADS``). On a box other runs share, torch's threads wait on each
    other, so give ``--torch-threads 1`` there (``benchmarks/train_threads.py`` measures the
    pairs, ``benchmarks/RESULTS.md``)."""
    cores = available_cpus()
    env = env_threads or min(cores, num_envs)
    learner = torch_threads or cores
    picked = [
        f"{name} threads {value}" + (" (picked)" if given == 0 else "")
        for name, value, given in (("env", env, env_threads), ("torch", learner, torch_threads))
    ]
    picked[-1] += f", {INFERENCE_TORCH_THREADS} in rollouts"
    return env, learner, f"{cores} cores: " + ", ".join(picked)


@contextmanager
def using_torch_threads(count: int) -> Iterator[None]:
    """``torch.set_num_threads(count)`` inside the block, the count before it afterwards."""
    before = torch.get_num_threads()
    torch.set_num_threads(count)
    try:
        yield
    finally:
        torch.set_num_threads(before)
