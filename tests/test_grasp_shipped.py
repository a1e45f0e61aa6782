"""The default model shipped in the package: complete, small, torch-free at run time, ONNX = torch."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import dvsgrasp
from dvsgrasp.grasp import GRASPS, UNSEEN_CLASSES, default_model_dir, grasp_input, load_model


def test_shipped_model_is_complete_and_small():
    d = default_model_dir()
    files = {p.name: p.stat().st_size for p in d.iterdir() if p.is_file()}
    assert {"model.onnx", "metadata.json", "knn.npz"} <= set(files)
    assert sum(files.values()) < 5 * 2**20
    m = load_model()
    meta = m.metadata
    assert meta["grasps"] == list(GRASPS)
    assert meta["input"]["orientation"] == "prst"  # trained on the estimated orientation, as the paper
    assert meta["dataset"]["manifest_sha256"] and meta["dataset"]["seed"] is not None
    assert not set(meta["split"]["train_classes"]) & set(UNSEEN_CLASSES)
    assert len(meta["split"]["train_classes"]) == 15
    # the pipeline calls grasp_input with its defaults: they must be the model's input parameters
    assert m.input_kwargs == {"size": 64, "scale": "sensor", "roi_fraction": 0.98}


def _windows(path, n=6):
    rec = dvsgrasp.read_events(path)
    ev = rec.events
    est = dvsgrasp.estimate_orientation
    out = []
    for k in np.linspace(0, len(ev) // 2000 - 1, n).astype(int):
        w = ev[k * 2000 : (k + 1) * 2000]
        out.append(grasp_input(w, est(w, rec.sensor_size, method="prst").angle_deg, sensor_size=rec.sensor_size))
    return np.stack(out)


@pytest.mark.real
def test_shipped_onnx_matches_torch_on_real_windows(pen_recording_path):
    pytest.importorskip("torch")
    from dvsgrasp.grasp._train import load_network, torch_probabilities

    x = _windows(pen_recording_path)
    np.testing.assert_allclose(load_model().predict(x), torch_probabilities(load_network(default_model_dir()), x), atol=1e-5, rtol=0)
    knn = load_model(classifier="knn")
    assert knn.predict(x).shape == (len(x), 3)


def test_shipped_model_runs_without_torch():
    code = (
        "import sys\n"
        "sys.modules['torch'] = None\n"
        "import numpy as np, dvsgrasp\n"
        "m = dvsgrasp.load_model()\n"
        "p = m.predict(np.zeros((64, 64), np.float32)[None])\n"
        "assert p.shape == (1, 3) and p.dtype == np.float64 and ((p >= 0) & (p <= 1)).all()\n"
        "print('ok')\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stderr


@pytest.mark.real
def test_evaluate_real_scores_the_heads_on_the_labelled_short_pen(real_dir, tmp_path, capsys):
    import json
    from pathlib import Path

    from dvsgrasp.cli import main

    labels = Path(__file__).resolve().parents[1] / "labels" / "real" / "DVS128-2017-03-21-short.json"
    assert main(["evaluate", "--real", str(labels), "--data", str(real_dir), "--report", str(tmp_path)]) == 0
    assert "62 labelled windows" in capsys.readouterr().out
    (f,) = json.loads((tmp_path / "real.json").read_text())["files"]
    g = f["grasp"]
    assert 0 < g["n_scored"] <= f["n_labelled"] == 62 and sum(g["decided"].values()) == pytest.approx(1.0)
    # a pen is pinch in Table I; the shipped model must keep saying so on most of this real recording
    assert g["applicable"] >= 0.8 and g["decided"]["pinch"] == g["applicable"]
    assert f["command"]["verdict"] == "right" and f["command"]["grasp"] == "pinch"
    page = (tmp_path / "index.html").read_text()
    assert "Real recordings" in page and "real.json" in page


def test_the_classifiers_are_a_registry_and_an_unknown_one_is_refused():
    from dvsgrasp.grasp import CLASSIFIERS, load_model

    assert set(CLASSIFIERS) == {"cnn", "knn"}
    for name in CLASSIFIERS:
        assert load_model(classifier=name).predict(np.zeros((1, 64, 64), np.float32)).shape == (1, 3)
    with pytest.raises(ValueError, match="classifier must be one of"):
        load_model(classifier="svm")
