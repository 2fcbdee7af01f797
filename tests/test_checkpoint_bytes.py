"""Whatever bytes a checkpoint file holds, loading it gives a CheckpointError or a checkpoint.

Random files of many sizes, every few hundred bytes' prefix of a shipped policy, zips with a
checkpoint's layout and garbage inside, and well-formed pickles of the wrong content: each is
refused with the one-line CheckpointError (and, through the command line, a non-zero exit and
one line on stderr), never another exception from deep inside torch.load or later code.
"""

import copy
import io
import pickle
import subprocess
import sys
import warnings
import zipfile
from pathlib import Path

import numpy as np
import pytest
import torch

from agents.checkpoint import PRETRAINED_DIR, load_checkpoint, save_checkpoint
from agents.cli import main
from agents.errors import CheckpointError

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = sorted(PRETRAINED_DIR.glob("*.pt"))


def refused(path: Path, what: object = "") -> str:
    """The CheckpointError's message for ``path``; fails on any other outcome or a warning."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            load_checkpoint(path)
        except CheckpointError as exc:
            message = str(exc)
        else:
            pytest.fail(f"{what}: loaded")
    assert caught == [], (what, [str(w.message) for w in caught])
    assert len(message.splitlines()) == 1, message
    return message


def loads_or_refused(path: Path) -> None:
    """Either a checkpoint that passed every check, or a CheckpointError: nothing else."""
    try:
        payload = load_checkpoint(path)
    except CheckpointError:
        return
    assert isinstance(payload, dict) and payload["format_version"] == 1


def cli_refuses(path: Path, capsys) -> str:
    """``python -m agents evaluate PATH`` in-process: non-zero, one line on stderr."""
    rc = main(["evaluate", str(path), "--episodes", "1"])
    err = capsys.readouterr().err
    assert rc != 0
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert err.startswith("error: ") and str(path) in err
    return err


def test_there_are_shipped_policies_to_cut_up():
    assert {p.stem for p in SHIPPED} >= {"ppo", "ppo-icm", "ppo-hardcore"}


def test_random_files_of_many_sizes_are_refused(tmp_path):
    rng = np.random.default_rng(20241219)
    # Sizes from empty to 20 kB. Of every ten files two start like a pickle (a protocol byte)
    # and two like a zip (a local header, an end record): the unpickler and the zip reader
    # both get garbage past their first check.
    sizes = np.concatenate([np.arange(0, 40), rng.integers(40, 20_000, 460)])
    starts = {0: b"\x80\x02", 1: b"\x80", 2: b"PK\x03\x04", 3: b"PK\x05\x06"}
    path = tmp_path / "random.pt"
    messages = set()
    for k, size in enumerate(sizes):
        data = bytearray(rng.integers(0, 256, int(size), dtype=np.uint8).tobytes())
        head = starts.get(k % 10, b"")
        data[: len(head)] = head[: len(data)]
        path.write_bytes(bytes(data))
        messages.add(refused(path, (k, size)).split("[")[-1])
    assert len(sizes) == 500
    assert len(messages) > 1  # torch failed in several ways, all of them reported as one


@pytest.mark.parametrize("shipped", SHIPPED, ids=lambda p: p.stem)
def test_every_prefix_of_a_shipped_policy_is_refused(tmp_path, shipped):
    data = shipped.read_bytes()
    path = tmp_path / "truncated.pt"
    for n in range(0, len(data), 300):
        path.write_bytes(data[:n])
        assert "not a readable checkpoint" in refused(path, n)
    path.write_bytes(data)
    assert load_checkpoint(path)["format_version"] == 1  # the whole file still loads


def _members(shipped: Path) -> dict[str, bytes]:
    with zipfile.ZipFile(shipped) as z:
        return {name: z.read(name) for name in z.namelist()}


def _zip(path: Path, members: dict[str, bytes]) -> Path:
    with zipfile.ZipFile(path, "w", zipfile.ZIP_STORED) as z:
        for name, data in members.items():
            z.writestr(name, data)
    return path


def test_zips_laid_out_as_a_checkpoint_with_garbage_inside_are_refused(tmp_path):
    members = _members(PRETRAINED_DIR / "ppo.pt")
    (pkl,) = [n for n in members if n.endswith("/data.pkl")]
    # The same members written again load: what follows changes only what it says it does.
    assert load_checkpoint(_zip(tmp_path / "same.pt", members))["env_id"] == "PlanarBiped-v0"
    rng = np.random.default_rng(7)

    def garbage(n: int) -> bytes:
        return rng.integers(0, 256, n, dtype=np.uint8).tobytes()

    cases = {
        "random data.pkl": {**members, pkl: garbage(len(members[pkl]))},
        "pickle header then garbage": {**members, pkl: b"\x80\x02" + garbage(3000)},
        "empty data.pkl": {**members, pkl: b""},
        "no data.pkl": {k: v for k, v in members.items() if k != pkl},
        "garbage version": {**members, "archive/version": garbage(8)},
        "garbage byte order": {**members, "archive/byteorder": garbage(6)},
        "no tensor data": {k: v for k, v in members.items() if "/data/" not in k},
        "short tensor data": {
            k: v[: len(v) // 2] if "/data/" in k else v for k, v in members.items()
        },
        "a pickle of a list": {**members, pkl: pickle.dumps([1, 2, 3], protocol=2)},
        "a pickle of a str": {**members, pkl: pickle.dumps("checkpoint", protocol=2)},
    }
    for name, case in cases.items():
        refused(_zip(tmp_path / "case.pt", case), name)
    # data.pkl cut short at every few bytes: the unpickler meets every kind of end.
    for n in range(0, len(members[pkl]), 37):
        refused(_zip(tmp_path / "cut.pt", {**members, pkl: members[pkl][:n]}), n)
    # Single bytes of data.pkl overwritten: a checkpoint that passes the checks, or refused.
    for _ in range(300):
        broken = bytearray(members[pkl])
        broken[int(rng.integers(len(broken)))] = int(rng.integers(256))
        loads_or_refused(_zip(tmp_path / "flip.pt", {**members, pkl: bytes(broken)}))


def _payload() -> dict:
    return torch.load(PRETRAINED_DIR / "ppo.pt", weights_only=True)


def _wrong(path: Path, change) -> Path:
    payload = copy.deepcopy(_payload())
    change(payload)
    return save_checkpoint(path, payload)


def _set(keys: tuple, value):
    def change(payload: dict) -> None:
        target = payload
        for key in keys[:-1]:
            target = target[key]
        target[keys[-1]] = value

    return change


def _replace_all(payload: dict) -> None:
    payload.clear()
    payload[0] = "x"


def _spoilt_collector(**spoil):
    """A change that gives the payload a PPO run's saved collector with one field spoiled: a
    dtype, a shape (a tuple) or a value to fill it with."""

    def change(payload: dict) -> None:
        n = payload["config"]["num_envs"]
        parts = {"obs_raw": torch.zeros(n, 24), "ep_return": torch.zeros(n, dtype=torch.float64),
                 "ep_length": torch.zeros(n, dtype=torch.int64)}  # fmt: skip
        for key, how in spoil.items():
            if isinstance(how, torch.dtype):
                parts[key] = parts[key].to(how)
            elif isinstance(how, tuple):
                parts[key] = torch.zeros(how, dtype=parts[key].dtype)
            else:
                parts[key] = torch.full_like(parts[key], how)
        payload.update(collector={**parts, "episodes": 3})

    return change


WRONG_CONTENT = {
    "not a dict of the fields": _replace_all,
    "format is True": _set(("format_version",), True),
    "format 2": _set(("format_version",), 2),
    "env id a number": _set(("env_id",), 5),
    "algo None": _set(("algo",), None),
    "config a list": _set(("config",), [1, 2]),
    "config with an int key": _set(("config", 3), 4),
    "config with an unknown field": _set(("config", "frobnicate"), 1),
    "config widths a string": _set(("config", "actor_hidden"), "abc"),
    "config widths an int": _set(("config", "actor_hidden"), 256),
    "config widths huge": _set(("config", "actor_hidden"), [10**9, 10**9]),
    "config gamma a string": _set(("config", "gamma"), "0.99"),
    "config seed a float": _set(("config", "seed"), 1.5),
    "config normalize_obs a string": _set(("config", "normalize_obs"), "yes"),
    "config unknown algo": _set(("config", "algo"), "dqn"),
    "architecture a list": _set(("architecture",), [24, 4]),
    "obs_dim a string": _set(("architecture", "obs_dim"), "24"),
    "act_dim zero": _set(("architecture", "act_dim"), 0),
    "act_dim another": _set(("architecture", "act_dim"), 6),
    "actor an int": _set(("actor",), 5),
    "actor empty": _set(("actor",), {}),
    "actor weight an int": _set(("actor", "net.0.weight"), 5),
    "actor weight a list": _set(("actor", "net.0.weight"), [[0.0] * 24] * 256),
    "actor weight NaN": _set(("actor", "net.0.weight"), torch.full((256, 24), float("nan"))),
    "actor weight the wrong shape": _set(("actor", "net.0.weight"), torch.zeros(64, 24)),
    "actor missing a layer": lambda p: p["actor"].pop("net.4.bias"),
    "actor an extra tensor": _set(("actor", "net.6.weight"), torch.zeros(4)),
    "actor sparse": _set(("actor", "log_std"), torch.zeros(4).to_sparse()),
    "critic a string": _set(("critic",), "critic"),
    "normalizer a list": _set(("normalizer",), [0.0]),
    "normalizer without m2": lambda p: p["normalizer"].pop("m2"),
    "normalizer shape other": _set(("normalizer", "shape"), [23]),
    "normalizer shape an int": _set(("normalizer", "shape"), 24),
    "normalizer count negative": _set(("normalizer", "count"), -1),
    "normalizer count a float": _set(("normalizer", "count"), 3.5),
    "normalizer mean a list": _set(("normalizer", "mean"), [0.0] * 24),
    "normalizer mean short": _set(("normalizer", "mean"), torch.zeros(23, dtype=torch.float64)),
    "normalizer mean ints": _set(("normalizer", "mean"), torch.zeros(24, dtype=torch.int64)),
    "normalizer m2 negative": _set(("normalizer", "m2"), -torch.ones(24, dtype=torch.float64)),
    "normalizer clip a string": _set(("normalizer", "clip"), "10"),
    "normalizer eps infinite": _set(("normalizer", "eps"), float("inf")),
    "counters a list": _set(("counters",), [1, 2]),
    "global step a string": _set(("counters", "global_step"), "100"),
    "recent returns a string": _set(("recent_returns",), "300"),
    "recent returns with None": _set(("recent_returns",), [1.0, None]),
    "actor_opt a list": _set(("actor_opt",), []),
    "collector without tensors": _set(("collector",), {"episodes": 3}),
    "collector lengths in bfloat16": _spoilt_collector(ep_length=torch.bfloat16),
    "collector lengths negative": _spoilt_collector(ep_length=-1),
    "collector returns of another shape": _spoilt_collector(ep_return=(3,)),
    "collector returns NaN": _spoilt_collector(ep_return=float("nan")),
    "rng a list": _set(("rng",), [1]),
    "validation a list": _set(("validation",), [1.0]),
    "validation best NaN": _set(
        ("validation",), {"next_step": 0, "best": float("nan"), "best_step": 0, "last_step": 0}
    ),
    "validation best a tensor": _set(
        ("validation",), {"next_step": 0, "best": torch.zeros(2), "best_step": 0, "last_step": 0}
    ),
    "reward_scaler a list": _set(("reward_scaler",), [1.0]),
    "reward_scaler returns 0-d": lambda p: p.update(
        reward_scaler={"returns": torch.tensor(0.0, dtype=torch.float64), "stats": {}}
    ),
    "reward_scaler returns in bfloat16": lambda p: p.update(
        reward_scaler={"returns": torch.zeros(32, dtype=torch.bfloat16), "stats": {}}
    ),
    "reward_scaler returns NaN": lambda p: p.update(
        reward_scaler={"returns": torch.full((32,), float("nan"), dtype=torch.float64), "stats": {}}
    ),
    "config normalize_rewards a string": _set(("config", "normalize_rewards"), "yes"),
    "reward_scaler without returns": _set(("reward_scaler",), {"stats": {}}),
    "reward_scaler stats of another shape": lambda p: p.update(
        reward_scaler={"returns": torch.zeros(32, dtype=torch.float64), "stats": p["normalizer"]}
    ),
    "env_state a string": _set(("env_state",), "state"),
    "env_state a dict without the native snapshot": _set(("env_state",), {"envs": []}),
    "icm a string on a curiosity run": lambda p: (
        p["config"].update(algo="ppo-icm"),
        p.update(icm="icm", algo="ppo-icm"),
    ),
}


@pytest.mark.parametrize("case", WRONG_CONTENT, ids=str)
def test_well_formed_pickles_of_wrong_content_are_refused_in_load_and_the_cli(
    tmp_path, case, capsys
):
    path = _wrong(tmp_path / "wrong.pt", WRONG_CONTENT[case])
    message = refused(path)
    assert "not a readable checkpoint" not in message  # it is readable: its content is wrong
    cli_refuses(path, capsys)


def test_the_unchanged_payload_saved_again_loads(tmp_path):
    path = _wrong(tmp_path / "same.pt", lambda p: None)
    assert load_checkpoint(path)["architecture"]["obs_dim"] == 24


@pytest.mark.parametrize(
    "env_state",
    [{"native": {"episodes": torch.zeros(2)}}, [{"episode": 0, "actions": torch.zeros(0, 4)}]],
    ids=["native vector env", "one per env"],
)
def test_a_training_runs_fields_of_the_right_kind_load(tmp_path, env_state):
    # The resume fields as a run writes them: optimizers keyed by parameter index, and the
    # env snapshot of a native vector env (a dict) or of a SyncVectorEnv (a list per env).
    adam = torch.optim.Adam([torch.nn.Parameter(torch.zeros(2))]).state_dict()

    def add(payload: dict) -> None:
        n = payload["config"]["num_envs"]  # the saved observations are one per env
        payload.update(
            actor_opt=adam, critic_opt=adam, icm=None, icm_opt=None, env_state=env_state,
            collector={"obs_raw": torch.zeros(n, 24), "ep_return": torch.zeros(n),
                       "ep_length": torch.zeros(n), "episodes": 3},
            rng={"torch": torch.get_rng_state()},
        )  # fmt: skip

    assert load_checkpoint(_wrong(tmp_path / "run.pt", add))["collector"]["episodes"] == 3


def test_cli_refuses_random_truncated_and_garbage_zip_files(tmp_path, capsys):
    data = (PRETRAINED_DIR / "ppo.pt").read_bytes()
    members = _members(PRETRAINED_DIR / "ppo.pt")
    (pkl,) = [n for n in members if n.endswith("/data.pkl")]
    files = {
        "index_error.pt": _random_bytes(17),  # torch.load's IndexError before the fix
        "key_error.pt": _random_bytes(62),  # its KeyError
        "unicode_error.pt": _random_bytes(54),  # its UnicodeDecodeError
        "truncated.pt": data[: len(data) // 3],
    }
    for name, content in files.items():
        (tmp_path / name).write_bytes(content)
        cli_refuses(tmp_path / name, capsys)
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        for k, v in members.items():
            z.writestr(k, v if k != pkl else b"\x80\x02" + v[100:])
    (tmp_path / "zip.pt").write_bytes(buf.getvalue())
    cli_refuses(tmp_path / "zip.pt", capsys)


def _random_bytes(seed: int, head: bytes = b"") -> bytes:
    return head + np.random.default_rng(seed).integers(0, 256, 3000, dtype=np.uint8).tobytes()


def test_python_m_agents_evaluate_on_garbage_prints_one_line(tmp_path):
    # As a user runs it. Before the fix torch.load raised IndexError (pop from empty list) on
    # the first file, and on the second warned of pickle protocol 61 then raised KeyError.
    bad = tmp_path / "bad.pt"
    for content in (_random_bytes(17), _random_bytes(62, b"\x80\x3d")):
        bad.write_bytes(content)
        done = subprocess.run(
            [sys.executable, "-m", "agents", "evaluate", str(bad)],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert done.returncode != 0
        assert done.stderr.count("\n") == 1 and done.stderr.startswith("error: "), done.stderr
        assert "not a readable checkpoint" in done.stderr
