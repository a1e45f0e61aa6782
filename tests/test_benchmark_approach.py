"""benchmarks/approach.py: the defaults scored by growth on a (tiny) approach build."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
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
    from dvsgrasp.grasp import TABLE_I
    from dvsgrasp.orientation import angle_error

    for col in ("seen", "unseen"):  # each rate from the commands themselves, against the manifest's truth
        issued = [c for c in res["commands"] if c["column"] == col and c["issued"]]
        c = res[f"commands_{col}"]
        assert c["issued"] == len(issued) / c["approaches"]
        if issued:
            angle = [angle_error(x["angle_deg"], x["axis_deg"]) > 10.0 for x in issued]
            grasp = [x["grasp"] not in TABLE_I[x["class"]] for x in issued]
            assert c["wrong_angle"] == np.mean(angle) and c["wrong_grasp"] == np.mean(grasp)
            assert c["wrong"] == np.mean(np.logical_or(angle, grasp))
    # a build without a reach is refused with the reason
    build_benchmark(tmp_path / "plain", seed=1, classes=["pen"], instances=1, rotation_step=180.0, workers=1,
                    progress=False)
    bad = subprocess.run([sys.executable, str(SCRIPT), str(tmp_path / "plain")], capture_output=True, text=True,
                         timeout=120)
    assert bad.returncode != 0 and "not an approach build" in bad.stderr
