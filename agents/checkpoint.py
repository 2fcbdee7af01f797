"""Checkpoints: atomic writes, validated loads with clear CheckpointError messages.

A checkpoint is a dict of tensors and plain Python values only, so it loads with
``torch.load(weights_only=True)`` (no arbitrary pickle code runs on load).
"""

from __future__ import annotations

import os
import pickle
import zipfile
from pathlib import Path
from typing import Any

import torch

from agents.errors import CheckpointError

FORMAT_VERSION = 1
CHECKPOINT_NAME = "checkpoint.pt"
REQUIRED_KEYS = (
    "format_version",
    "env_id",
    "algo",
    "config",
    "architecture",
    "actor",
    "critic",
    "normalizer",
    "counters",
)


# Trained policies that ship with the package, loaded by name (``evaluate ppo-seed``).
PRETRAINED_DIR = Path(__file__).resolve().parent / "pretrained"


def pretrained_names() -> list[str]:
    return sorted(p.stem for p in PRETRAINED_DIR.glob("*.pt"))


def resolve(path: str | os.PathLike) -> Path:
    """A checkpoint file, a run directory holding ``checkpoint.pt``, or a shipped policy's name."""
    p = Path(path)
    if p.is_dir():
        p = p / CHECKPOINT_NAME
        if not p.exists():
            raise CheckpointError(f"no {CHECKPOINT_NAME} in run directory {p.parent}")
    elif not p.exists():
        shipped = PRETRAINED_DIR / f"{path}.pt"
        if shipped.exists():
            return shipped
        names = ", ".join(pretrained_names()) or "none"
        raise CheckpointError(f"checkpoint not found: {p} (shipped policies: {names})")
    return p


def export_policy(src: str | os.PathLike, dst: str | os.PathLike) -> Path:
    """Write a run's policy alone (no optimizer or env state): small enough to ship."""
    payload = load_checkpoint(src)
    slim = {key: payload[key] for key in REQUIRED_KEYS}
    slim["recent_returns"] = payload.get("recent_returns", [])
    return save_checkpoint(dst, slim)


def save_checkpoint(path: str | os.PathLike, payload: dict[str, Any]) -> Path:
    """Write ``payload`` atomically: a temp file in the same directory, fsync, os.replace.

    A crash (even SIGKILL) mid-write leaves the previous checkpoint intact.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        with open(tmp, "wb") as f:
            torch.save(payload, f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def load_checkpoint(
    path: str | os.PathLike,
    env_id: str | None = None,
    architecture: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Load and check a checkpoint.

    Raises CheckpointError if it is missing, not a readable checkpoint, of another format
    version, or (when given) for another env id or another network architecture.
    """
    p = resolve(path)
    try:
        payload = torch.load(p, map_location="cpu", weights_only=True)
    except (
        RuntimeError,
        EOFError,
        OSError,
        zipfile.BadZipFile,
        pickle.UnpicklingError,
        ValueError,
    ) as exc:
        raise CheckpointError(
            f"{p} is not a readable checkpoint (corrupt or truncated file?) [{type(exc).__name__}]"
        ) from None
    if not isinstance(payload, dict) or any(k not in payload for k in REQUIRED_KEYS):
        raise CheckpointError(f"{p} is not an agents checkpoint (missing fields)")
    if payload["format_version"] != FORMAT_VERSION:
        raise CheckpointError(
            f"{p} has checkpoint format {payload['format_version']}, this code reads "
            f"format {FORMAT_VERSION}"
        )
    if env_id is not None and payload["env_id"] != env_id:
        raise CheckpointError(f"{p} was trained on {payload['env_id']!r}, not {env_id!r}")
    if architecture is not None and payload["architecture"] != architecture:
        diff = describe_mismatch(payload["architecture"], architecture)
        raise CheckpointError(f"{p} holds another architecture: {diff}")
    return payload


def describe_mismatch(found: dict[str, Any], expected: dict[str, Any]) -> str:
    """'key: checkpoint X, expected Y' for each differing key."""
    keys = sorted(set(found) | set(expected))
    return "; ".join(
        f"{k}: checkpoint {found.get(k)!r}, expected {expected.get(k)!r}"
        for k in keys
        if found.get(k) != expected.get(k)
    )


def load_module_state(module: torch.nn.Module, state: dict[str, Any], what: str) -> None:
    """``load_state_dict`` with the shape/key error turned into a CheckpointError."""
    try:
        module.load_state_dict(state)
    except RuntimeError as exc:
        raise CheckpointError(
            f"checkpoint {what} does not fit this architecture: {str(exc).splitlines()[0]}"
        ) from None
