"""benchmarks/env_speed.py: every ratio it prints, as the median of its rounds."""

import re
import sys

from benchmarks import env_speed
from tests.conftest import requires_box2d


@requires_box2d
def test_rounds_report_each_ratio_as_the_median_of_its_rounds(monkeypatch, capsys):
    argv = [
        "env_speed.py",
        "--sizes",
        "2",
        "--steps",
        "40",
        "--rounds",
        "3",
        "--no-async",
        "--randomize",
    ]
    monkeypatch.setattr(sys, "argv", argv)
    env_speed.main()
    out = capsys.readouterr().out
    assert out.count("round ") == 3
    ratio = r"PlanarBiped-v1 single env / Box2D single \(target >= 1.5\): "
    ratio += r"([\d.]+)x \(rounds: (.*)\)"
    line = re.search(ratio, out)
    assert line is not None, out
    rounds = sorted(float(v) for v in line.group(2).split(", "))
    assert len(rounds) == 3 and float(line.group(1)) == rounds[1]
    assert "PlanarBiped-v1 native N=2, 2 thread(s): floor / native (target <= 1.3)" in out
    assert "PlanarBiped-v1 native N=2, 1 thread(s): randomized / plain (target >= 0.9)" in out
