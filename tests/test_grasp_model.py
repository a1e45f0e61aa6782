"""Training on a tiny dataset, the model directory, the torch-free run-time, ONNX parity and the k-NN."""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
from _grasp_shapes import shape_events, write_tiny_benchmark

import dvsgrasp
from dvsgrasp.errors import ModelError
from dvsgrasp.grasp import GRASPS, KnnGraspModel, grasp_input, grasp_metrics, grasp_targets, load_grasp_data, load_model

pytest.importorskip("torch")

TINY_PARAMS = {"sample_budget": 3000, "batch_size": 32, "knn_reference_per_class": 20}
CLASSES = ("bottle", "pen", "mobile_phone", "can", "toy_car", "spoon", "table_tennis_bat")


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    from dvsgrasp.grasp._train import train_model

    root = write_tiny_benchmark(tmp_path_factory.mktemp("bench"), classes=CLASSES, instances=2, windows=6)
    out = tmp_path_factory.mktemp("model")
    meta = train_model(root, out, seed=3, orientation="truth", params=TINY_PARAMS, progress=False)
    return root, out, meta


@pytest.mark.slow
def test_training_writes_a_complete_model_dir(tiny):
    root, out, meta = tiny
    assert {p.name for p in out.iterdir()} >= {"weights.pt", "model.onnx", "knn.npz", "metadata.json"}
    on_disk = json.loads((out / "metadata.json").read_text())
    assert on_disk == json.loads(json.dumps(meta))
    assert on_disk["grasps"] == list(GRASPS)
    assert on_disk["dataset"]["manifest_sha256"] and on_disk["package_version"] == dvsgrasp.__version__
    assert on_disk["split"]["train_classes"] == sorted({"bottle", "pen", "mobile_phone", "can", "toy_car"})
    assert on_disk["split"]["test_seen_instances"] == {c: [1] for c in on_disk["split"]["train_classes"]}
    loss = on_disk["training"]["loss_per_epoch"]
    assert loss[-1] < 0.6 * loss[0]  # it learned


def test_tiny_model_separates_the_shapes(tiny):
    root, out, _ = tiny
    data = load_grasp_data(root, orientation="truth", progress=False)
    model = load_model(out)
    seen = data.subset(~data.unseen)
    m = grasp_metrics(model.predict(seen.inputs), seen.classes, model.thresholds)
    assert m["paper_rule"] >= 0.9
    assert m["head_balanced_accuracy"]["pinch"] >= 0.75


@pytest.mark.slow
def test_training_is_seeded(tiny, tmp_path):
    from dvsgrasp.grasp._train import train_network

    root, _, _ = tiny
    data = load_grasp_data(root, orientation="truth", progress=False).subset(slice(0, 40))
    params = {**TINY_PARAMS, "sample_budget": 80}
    a, _ = train_network(data.inputs, data.targets, seed=7, params=params, progress=False)
    b, _ = train_network(data.inputs, data.targets, seed=7, params=params, progress=False)
    c, _ = train_network(data.inputs, data.targets, seed=8, params=params, progress=False)
    sa, sb, sc = a.state_dict(), b.state_dict(), c.state_dict()
    assert all(np.array_equal(sa[k].numpy(), sb[k].numpy()) for k in sa)
    assert not all(np.array_equal(sa[k].numpy(), sc[k].numpy()) for k in sa)


def test_heads_are_independent():
    # grouped convolutions: changing one head's weights leaves the other two heads' outputs unchanged
    import torch

    from dvsgrasp.grasp._model import build_network

    torch.manual_seed(0)
    net = build_network().eval()
    x = torch.rand(4, 1, 64, 64)
    with torch.no_grad():
        before = net(x)
        for p in net.parameters():
            # the first block of output channels of every layer belongs to the power head
            p[: p.shape[0] // 3] += 0.5
        after = net(x)
    assert not torch.allclose(before[:, 0], after[:, 0])
    torch.testing.assert_close(before[:, 1:], after[:, 1:])


def test_ensemble_members_are_independent_and_averaged():
    import torch

    from dvsgrasp.grasp._model import build_network

    torch.manual_seed(0)
    net = build_network(members=3).eval()
    x = torch.rand(5, 1, 64, 64)
    with torch.no_grad():
        logits = net(x)
        assert logits.shape == (5, 9)
        by_member = torch.sigmoid(logits.double()).view(5, 3, 3)
        torch.testing.assert_close(net.probabilities(x), by_member.mean(1))
        assert not torch.allclose(by_member[:, 0], by_member[:, 1])  # own initialisation each
        # one frame per member (training) equals the shared frame when the frames are the same
        torch.testing.assert_close(net(x.expand(-1, 3, -1, -1)), logits)
        for prm in net.parameters():  # the first third of every layer's channels is member 0
            prm[: prm.shape[0] // 3] += 0.5
        after = torch.sigmoid(net(x).double()).view(5, 3, 3)
    assert not torch.allclose(by_member[:, 0], after[:, 0])
    torch.testing.assert_close(by_member[:, 1:], after[:, 1:])
    with pytest.raises(ValueError):
        build_network(members=0)


@pytest.mark.slow
def test_ensemble_is_the_mean_of_its_separately_trained_members(tiny, tmp_path):
    from dvsgrasp.grasp._model import DEFAULT_ARCH
    from dvsgrasp.grasp._train import load_network, torch_probabilities, train_model, train_network

    root, _, _ = tiny
    data = load_grasp_data(root, orientation="truth", progress=False)
    x, y = data.inputs[:40], data.targets[:40]
    params = {**TINY_PARAMS, "sample_budget": 80}
    one = {**DEFAULT_ARCH, "members": 1}
    singles = [torch_probabilities(train_network(x, y, seed=s, arch=one, params=params, progress=False)[0], x) for s in (5, 6)]
    net, history = train_network(x, y, seed=5, arch={**DEFAULT_ARCH, "members": 2}, params=params, progress=False)
    np.testing.assert_allclose(torch_probabilities(net, x), np.mean(singles, axis=0), atol=1e-6)
    assert len(history["loss"]) == history["epochs"]

    out = tmp_path / "ens"
    meta = train_model(root, out, seed=3, orientation="truth", params={**TINY_PARAMS, "sample_budget": 400},
                       arch={"members": 2}, progress=False)
    assert meta["arch"]["members"] == 2 and meta["training"]["member_seeds"] == [3, 4]
    p_onnx = load_model(out).predict(data.inputs[:16])
    assert p_onnx.shape == (16, 3)
    np.testing.assert_allclose(p_onnx, torch_probabilities(load_network(out), data.inputs[:16]), atol=1e-5, rtol=0)


def test_confident_heads_do_not_tie(tmp_path):
    # Logits 20 (power) and 25 (tripod) are both 1.0 as float32 probabilities, so the arg-max would take
    # power by column order. The graph's float64 sigmoid keeps them apart.
    import onnx
    import onnxruntime as ort
    import torch

    from dvsgrasp.grasp._model import build_network, onnx_graph

    net = build_network(members=1).eval()
    with torch.no_grad():
        net.classifier.out.weight.zero_()
        net.classifier.out.bias.copy_(torch.tensor([20.0, -5.0, 25.0]))
    assert torch.sigmoid(torch.tensor([20.0, 25.0])).tolist() == [1.0, 1.0]  # the float32 tie
    path = tmp_path / "m.onnx"
    onnx.save(onnx_graph(net.state_dict()), str(path))
    p = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"]).run(None, {"input": np.zeros((1, 1, 64, 64), np.float32)})[0]
    assert p.dtype == np.float64 and p[0, 0] < p[0, 2] < 1.0 and int(np.argmax(p[0])) == GRASPS.index("tripod")


def _real_windows(path: Path, n: int = 8) -> np.ndarray:
    rec = dvsgrasp.read_events(path)
    ev = rec.events
    step = max(1, (len(ev) // 2000) // n)
    frames = [grasp_input(ev[k * 2000 : (k + 1) * 2000], angle, sensor_size=rec.sensor_size)
              for k, angle in zip(range(0, step * n, step), np.linspace(-80, 80, n))]
    return np.stack(frames)


@pytest.mark.real
def test_onnx_matches_torch_on_real_windows(tiny, pen_recording_path):
    from dvsgrasp.grasp._train import load_network, torch_probabilities

    _, out, _ = tiny
    x = _real_windows(pen_recording_path)
    assert x.shape == (8, 64, 64) and x.any()
    p_torch = torch_probabilities(load_network(out), x)
    p_onnx = load_model(out).predict(x)
    assert p_onnx.dtype == np.float64 and p_onnx.shape == (8, 3)
    np.testing.assert_allclose(p_onnx, p_torch, atol=1e-5, rtol=0)
    # one window at a time (the pipeline's call) gives the same numbers
    np.testing.assert_allclose(load_model(out).predict(x[3][None]), p_onnx[3:4], atol=1e-6)


def test_export_command(tiny, tmp_path):
    from dvsgrasp.cli import main

    _, out, _ = tiny
    target = tmp_path / "copy.onnx"
    assert main(["export", str(out), "--onnx", str(target)]) == 0
    shutil.copytree(out, tmp_path / "m")
    shutil.copy(target, tmp_path / "m" / "model.onnx")
    x = np.stack([grasp_input(shape_events("pen", 0.0, seed=s), 0.0) for s in range(3)])
    np.testing.assert_allclose(load_model(tmp_path / "m").predict(x), load_model(out).predict(x), atol=1e-6)


def test_runtime_needs_no_torch(tiny):
    import subprocess

    _, out, _ = tiny
    code = (
        "import sys, numpy as np, dvsgrasp\n"
        "sys.modules['torch'] = None  # any import of torch now fails\n"
        f"m = dvsgrasp.load_model({str(out)!r})\n"
        "p = m.predict(np.zeros((2, 64, 64), np.float32))\n"
        "assert p.shape == (2, 3) and 'torch' not in [k for k, v in sys.modules.items() if v is not None]\n"
        "print('ok')\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stderr


def test_knn_classifier(tiny):
    root, out, meta = tiny
    knn = load_model(out, classifier="knn")
    assert isinstance(knn, KnnGraspModel) and knn.k == 2
    assert len(knn.reference) == meta["knn"]["n_reference"]
    x = knn.reference[:5].reshape(5, 64, 64)
    p = knn.predict(x)
    # a reference frame's nearest neighbour is itself
    np.testing.assert_array_equal(knn.neighbours(x, 1)[:, 0], np.arange(5))
    assert p.shape == (5, 3) and p.dtype == np.float32
    many = knn.predict_many_k(x, [1, 2, 3])
    np.testing.assert_array_equal(many[1] > 0.5, knn.reference_targets[:5])
    np.testing.assert_allclose(many[2], p)


def test_knn_votes_and_ties():
    ref = np.zeros((3, 4, 4), np.float32)
    ref[1] += 1.0
    ref[2] += 3.0
    targets = grasp_targets(["can", "pen", "table_tennis_bat"])
    knn = KnnGraspModel(ref, targets, k=2)
    q = np.full((1, 4, 4), 0.4, np.float32)  # nearest: can (0), then pen (1)
    s = knn.predict(q)[0]
    assert s[0] > s[1] > 0.49 and s[2] > 0.49  # power (nearer) beats pinch in a 1-1 vote
    assert GRASPS[int(np.argmax(knn.predict(np.full((1, 4, 4), 0.6, np.float32))))] == "pinch"
    with pytest.raises(ValueError):
        KnnGraspModel(ref, targets[:2])


def test_model_errors(tiny, tmp_path):
    _, out, _ = tiny
    with pytest.raises(ModelError, match="no such model directory"):
        load_model(tmp_path / "nope")
    with pytest.raises(ModelError, match="metadata.json"):
        load_model(tmp_path)
    bad = tmp_path / "bad"
    shutil.copytree(out, bad)
    (bad / "model.onnx").write_bytes(b"not onnx")
    with pytest.raises(ModelError, match="onnxruntime cannot load"):
        load_model(bad)
    meta = json.loads((out / "metadata.json").read_text())
    meta["thresholds"] = {"power": 0.5}
    (bad / "metadata.json").write_text(json.dumps(meta))
    with pytest.raises(ModelError, match="thresholds"):
        load_model(bad)
    (bad / "metadata.json").write_text("{")
    with pytest.raises(ModelError, match="unreadable"):
        load_model(bad)
    shutil.rmtree(bad)
    shutil.copytree(out, bad)
    (bad / "model.onnx").unlink()
    with pytest.raises(ModelError, match="missing"):
        load_model(bad)
    (bad / "knn.npz").unlink()
    with pytest.raises(ModelError, match="missing"):
        load_model(bad, classifier="knn")
    with pytest.raises(ValueError, match="classifier"):
        load_model(out, classifier="svm")
    with pytest.raises(ValueError, match="shape"):
        load_model(out).predict(np.zeros((2, 32, 32), np.float32))


@pytest.mark.slow
def test_train_command_with_estimated_orientation(tmp_path, capsys):
    """`dvsgrasp train` end to end on the paper's path: PRST+NDIST estimates, cache reused on the second run."""
    from dvsgrasp.cli import main

    root = write_tiny_benchmark(tmp_path / "bench", classes=("bottle", "pen", "spoon"), instances=2, windows=2)
    assert main(["train", str(root), "--out", str(tmp_path / "m"), "--seed", "1", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "trained 3 heads on 8 windows of 2 classes" in out
    meta = json.loads((tmp_path / "m" / "metadata.json").read_text())
    assert meta["input"]["orientation"] == "prst" and meta["training"]["seed"] == 1
    caches = list((root / "cache").glob("grasp_inputs_*.npz"))
    assert len(caches) == 1
    with np.load(caches[0]) as z:
        # the back-rotation used the estimates, which are close to (not equal to) the truth on clean outlines
        err = np.abs((z["angle_deg"] - z["axis_deg"] + 90) % 180 - 90)
        assert np.median(err) < 8 and np.any(err > 0)
    stamp = caches[0].stat().st_mtime_ns
    assert main(["train", str(root), "--out", str(tmp_path / "m2"), "--seed", "1", "--quiet"]) == 0
    assert caches[0].stat().st_mtime_ns == stamp  # read, not rebuilt
    assert (tmp_path / "m" / "weights.pt").read_bytes() == (tmp_path / "m2" / "weights.pt").read_bytes()
    assert main(["train", str(tmp_path / "nowhere"), "--out", str(tmp_path / "m3")]) == 1


def test_the_zoom_augmentation_spans_its_sizes_and_leaves_the_default_stream_alone():
    import torch

    from dvsgrasp.grasp._train import _augment

    x = torch.zeros(256, 1, 64, 64)
    x[:, :, 24:40, 24:40] = 1.0  # a 16 x 16 square: area 256 cells
    plain = _augment(x, torch.Generator().manual_seed(0), 0.0, False, 0.0)
    same = _augment(x, torch.Generator().manual_seed(0), 0.0, False, 0.0, zoom_log2=0.0)
    assert torch.equal(plain, same)  # zoom_log2 = 0 draws nothing: the shipped model's training is unchanged
    assert torch.allclose(plain.sum(dim=(1, 2, 3)), torch.full((256,), 256.0), atol=1e-3)
    area = _augment(x, torch.Generator().manual_seed(0), 0.0, False, 0.0, zoom_log2=1.0).sum(dim=(1, 2, 3))
    # a zoom of 2**u, u in [-1, 1], scales the area by 4**(-u): between a quarter and four times, both ends reached
    assert area.min() >= 256 / 4 * 0.9 and area.max() <= 256 * 4 * 1.1
    assert area.min() < 256 / 2 and area.max() > 256 * 2


def test_the_grasp_inputs_are_the_same_built_on_two_processes(tiny, tmp_path):
    root = tiny[0]
    serial = load_grasp_data(root, orientation="prst", progress=False, cache_dir=tmp_path / "a")
    pooled = load_grasp_data(root, orientation="prst", progress=False, cache_dir=tmp_path / "b", workers=2)
    for name in ("inputs", "classes", "instances", "recordings", "windows", "angle_deg", "reliable"):
        np.testing.assert_array_equal(getattr(serial, name), getattr(pooled, name))
    assert len(serial) > 0


@pytest.mark.slow
def test_train_window_option_and_the_pipeline_warns_on_another_window(tmp_path, capsys):
    """`dvsgrasp train --window N` trains on N-event windows and says so; a pipeline cutting other windows warns."""
    import warnings

    from dvsgrasp.cli import main
    from dvsgrasp.pipeline import Pipeline, PipelineConfig

    root = write_tiny_benchmark(tmp_path / "bench", classes=("bottle", "pen", "spoon"), instances=2, windows=2)
    assert main(["train", str(root), "--out", str(tmp_path / "m"), "--window", "1000", "--quiet"]) == 0
    assert "trained 3 heads on 16 windows of 2 classes" in capsys.readouterr().out  # twice the 2000-event count
    model = load_model(tmp_path / "m")
    assert model.metadata["input"]["window"] == 1000
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Pipeline((128, 128), PipelineConfig(n_events=1000), model=model)  # its own window: no warning
    with pytest.warns(UserWarning, match="trained on 1000-event windows and this pipeline cuts 2000-event"):
        Pipeline((128, 128), PipelineConfig(), model=model)
    with pytest.warns(UserWarning, match="trained on 2000-event windows"):
        Pipeline((128, 128), PipelineConfig(n_events=1000), model=load_model())


@pytest.mark.slow
def test_train_scale_option_makes_a_model_whose_pipeline_builds_roi_inputs(tmp_path):
    """`dvsgrasp train --scale roi`: the model's inputs fill the frame with the ROI box, and the pipeline's too."""
    from dvsgrasp.chain import WindowChain
    from dvsgrasp.cli import main

    root = write_tiny_benchmark(tmp_path / "bench", classes=("bottle", "pen", "spoon"), instances=2, windows=2)
    assert main(["train", str(root), "--out", str(tmp_path / "m"), "--scale", "roi", "--members", "1", "--quiet"]) == 0
    model = load_model(tmp_path / "m")
    assert model.metadata["input"]["scale"] == "roi" and model.input_kwargs["scale"] == "roi"
    # a small pen fills the roi input's width far more than the sensor-scaled one
    ev = shape_events("pen", 0.0, scale=0.4)
    wide = [int((WindowChain((128, 128), input_kwargs=kw).grasp_input(ev, 0.0).max(axis=0) > 0).sum())
            for kw in ({"scale": "sensor"}, model.input_kwargs)]
    assert wide[1] > 2 * wide[0]


def test_concat_joins_benchmarks_and_keeps_recordings_apart(tiny):
    from dvsgrasp.grasp._dataset import GraspData as GD

    root, _, _ = tiny
    a = load_grasp_data(root, orientation="truth", progress=False)
    both = GD.concat([a, a])
    assert len(both) == 2 * len(a)
    assert np.array_equal(both.inputs[len(a):], a.inputs) and np.array_equal(both.classes[len(a):], a.classes)
    # a recording number still names one recording: the second copy's are shifted past the first's
    assert set(both.recordings[: len(a)]).isdisjoint(both.recordings[len(a):])
    assert both.meta["dataset_dir"] == a.meta["dataset_dir"] and both.meta["also"][0]["n_windows"] == len(a)
    assert GD.concat([a]) is a
    with pytest.raises(ValueError):
        GD.concat([])


def test_train_command_also_trains_on_a_second_benchmark(tmp_path, capsys):
    """`dvsgrasp train DIR --also-train DIR2`: the second benchmark's training windows join the first's."""
    from dvsgrasp.cli import main

    kw = dict(classes=("bottle", "pen", "spoon"), windows=2)
    # the second build holds a third instance: on its own its split would train on instance 1, the first's held-out one
    first = write_tiny_benchmark(tmp_path / "a", instances=2, **kw)
    second = write_tiny_benchmark(tmp_path / "b", instances=3, **kw)
    args = ["--orientation", "truth", "--seed", "1", "--quiet", "--members", "1"]
    assert main(["train", str(first), "--out", str(tmp_path / "m1"), *args]) == 0
    assert main(["train", str(first), "--also-train", str(second), "--out", str(tmp_path / "m2"), *args]) == 0
    out = capsys.readouterr().out
    assert "trained 3 heads on 8 windows" in out and "trained 3 heads on 16 windows" in out
    meta = json.loads((tmp_path / "m2" / "metadata.json").read_text())
    assert meta["dataset"]["dir"] == str(first) and meta["dataset"]["also"][0]["dataset_dir"] == str(second)
    assert meta["split"]["n_train"] == 16  # 8 of the first's, 8 of the second's in the same roles (instance 0)
    assert meta["split"]["test_seen_instances"] == {"bottle": [1], "pen": [1]}
    assert meta["dataset"]["also"][0]["n_windows"] == 8


@pytest.mark.parametrize("argv, params", [([], None), (["--balanced"], {"balanced": True}),
                                          (["--no-balanced", "--zoom-log2", "1"], {"zoom_log2": 1.0, "balanced": False})])
def test_train_command_passes_the_loss_and_zoom_options_to_the_training(tmp_path, monkeypatch, argv, params):
    """`dvsgrasp train --balanced` (a class-balanced loss) and `--zoom-log2` reach `train_model` as its `params`."""
    import dvsgrasp.grasp._train as train
    from dvsgrasp.cli import main

    seen = {}

    def fake(dataset_dir, out, **kw):
        seen.update(kw)
        return {"training": {"epochs": 1, "train_seconds": 0.0},
                "split": {"n_train": 1, "train_classes": ["pen"], "n_test_seen": 0, "protocol": "instance", "n_test_unseen": 0},
                "arch": {}}

    monkeypatch.setattr(train, "train_model", fake)
    assert main(["train", str(tmp_path), "--out", str(tmp_path / "m"), "--quiet", *argv]) == 0
    assert seen["params"] == params
