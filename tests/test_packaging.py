"""The wheel: what it holds, and that the commands the README shows run from it alone."""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("bipedal_mj", "agents", "comparison")


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    pytest.importorskip("setuptools", reason="building the wheel needs setuptools")
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", str(ROOT), "--no-deps", "--no-build-isolation",
         "-q", "-w", str(out)],
        check=True, capture_output=True, cwd=out,
    )  # fmt: skip
    (path,) = out.glob("bipedal_mj-*.whl")
    return path


def test_wheel_holds_every_module_and_data_file(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    for package in PACKAGES:
        for module in (ROOT / package).glob("*.py"):
            assert f"{package}/{module.name}" in names, f"{package}/{module.name} is not in it"
    for data in (
        "bipedal_mj/assets/planar_biped.xml",
        "bipedal_mj/assets/box2d_start_state.json",
        "agents/pretrained/ppo.pt",
        "agents/pretrained/ppo-icm.pt",
        "comparison/fit_model.json",
    ):
        assert data in names, f"{data} is not in the wheel"
    assert not any(n.startswith(("tests/", "benchmarks/", "scripts/")) for n in names)


def test_commands_run_from_the_installed_wheel_alone(wheel, tmp_path):
    target = tmp_path / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(target),
         str(wheel)],
        check=True, capture_output=True,
    )  # fmt: skip
    # From a folder outside the checkout, with the wheel's packages first on the path.
    env = {**os.environ, "PYTHONPATH": str(target), "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}

    def run(*args: str) -> str:
        done = subprocess.run(
            [sys.executable, *args], cwd=tmp_path, env=env, capture_output=True, text=True
        )
        assert done.returncode == 0, f"{args}: {done.stderr[-2000:]}"
        return done.stdout

    where = run("-c", "import agents, bipedal_mj, comparison; print(bipedal_mj.__file__, "
                      "agents.__file__, comparison.__file__)")  # fmt: skip
    assert where.count(str(target)) == 3, where
    for package in PACKAGES:
        assert "usage" in run("-m", package, "--help")
    assert "average" in run("-m", "agents", "evaluate", "ppo", "--episodes", "2", "--num-envs", "2")
    assert "frames" in run("-m", "bipedal_mj", "record", "--out", "walk.mp4", "--max-steps", "5")
    assert (tmp_path / "walk.mp4").stat().st_size > 0
    fit = run("-c", "from comparison.differences import FIT_RESULTS; print(FIT_RESULTS.is_file())")
    assert fit.strip() == "True"
