"""benchmarks/approach.py: the defaults scored by growth on a (tiny) approach build."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from dvsgrasp.simulate import build_benchmark

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "approach.py"


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore:.*grown fourfold")  # a fast reach ends before its eighth window: expected here
def test_the_approach_benchmark_scores_windows_by_growth_and_the_commands(tmp_path):
    import json

    build_benchmark(tmp_path / "a", seed=1, classes=["pen", "fork"], instances=3, rotation_step=180.0, workers=1,
                    progress=False, min_windows=8, approach_range=(0.2, 0.4))
    out = subprocess.run([sys.executable, str(SCRIPT), str(tmp_path / "a"), "--json", str(tmp_path / "r.json"),
                          "--figure", str(tmp_path / "f.png")], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    res = json.loads((tmp_path / "r.json").read_text())
    assert sum(b["windows"] for b in res["bins"]) == res["windows"] > 0
    assert res["bins"][-1]["windows"] > 0  # a reach of 0.2-0.4 s grows the image past ×2.2 within 8 windows
    assert res["commands_seen"]["approaches"] == 4 and res["commands_unseen"]["approaches"] == 12  # pen i2; fork all
    assert (tmp_path / "f.png").stat().st_size > 10_000 and "growth at the command" in out.stdout
    for c in (res["commands_seen"], res["commands_unseen"]):  # a wrong command: its angle, its grasp or both
        if c["wrong"] is not None:
            assert max(c["wrong_angle"], c["wrong_grasp"]) <= c["wrong"] <= c["wrong_angle"] + c["wrong_grasp"]
    # a build without a reach is refused with the reason
    build_benchmark(tmp_path / "plain", seed=1, classes=["pen"], instances=1, rotation_step=180.0, workers=1,
                    progress=False)
    bad = subprocess.run([sys.executable, str(SCRIPT), str(tmp_path / "plain")], capture_output=True, text=True,
                         timeout=120)
    assert bad.returncode != 0 and "not an approach build" in bad.stderr
