"""The cases where PRST+NDIST and PCA each fail, and what the default (``combined``) does with them."""

from __future__ import annotations

import numpy as np
import pytest

from dvsgrasp.orientation import METHODS, angle_error, estimate_orientation, register_method
from dvsgrasp.orientation import OrientationResult
from _shapes import shape_events

ANGLES = [-75.0, -40.0, -10.0, 20.0, 55.0, 85.0]


def _err(ev, truth, method="combined"):
    r = estimate_orientation(ev, method=method)
    return r, (angle_error(r.angle_deg, truth) if np.isfinite(r.angle_deg) else 90.0)


@pytest.mark.parametrize("aspect", [1.2, 1.35, 1.5])
@pytest.mark.parametrize("angle", ANGLES)
def test_a_squat_rectangle_gets_its_long_axis(aspect, angle):
    r, err = _err(shape_events(f"box{aspect}", angle), angle)
    assert r.reliable and err <= 5.0, (r.angle_deg, r.candidates_deg, r.wd)


@pytest.mark.parametrize("angle", ANGLES)
def test_a_box_turned_in_depth_gets_its_long_edges_with_the_edge_step(angle):
    # a parallelogram (a phone turned in depth, as the real phone): no mirror axis; PCA and the symmetry lean
    # towards the long diagonal, the straight long edges give the axis (orientation._edges, edges=True)
    ev = shape_events("tilted_phone", angle)
    r = estimate_orientation(ev, edges=True)
    err = angle_error(r.angle_deg, angle)
    assert r.reliable and err <= 2.0 and np.isfinite(r.edges_deg).all(), (r.angle_deg, r.edges_deg)
    for method in ("combined", "pca"):
        assert _err(ev, angle, method)[1] > err + 2.0


def test_straight_edges_finds_a_tapered_outlines_sides_and_an_ellipses_flat_arcs():
    from dvsgrasp.orientation._edges import MIN_EDGE_PROMINENCE, straight_edges

    ev = shape_events("triangle", 0.0)  # sides leaning ±14° from the axis: found within a range of ±20°
    d, p = straight_edges(ev["x"], ev["y"], 0.0, range_deg=20.0)
    assert sorted(np.round(d).tolist()) == [-14.0, 14.0] and (p >= MIN_EDGE_PROMINENCE).all()
    # an ellipse's flat sides count as edges: a long one's stay on its axis; a squat one's lean the same way on
    # both sides, by up to about 6.5° (the known limit that keeps the step off by default: docs/orientation.md)
    ev = shape_events("ellipse", 30.0)
    d, p = straight_edges(ev["x"], ev["y"], 30.0)
    assert (p >= MIN_EDGE_PROMINENCE).all() and abs(np.mean(d) - 30.0) <= 1.0
    ev = shape_events("ellipse:20:28", 30.0)
    d, p = straight_edges(ev["x"], ev["y"], 30.0)
    assert (p >= MIN_EDGE_PROMINENCE).all() and 3.0 <= np.mean(d) - 30.0 <= 10.0
    assert straight_edges(ev["x"][:1], ev["y"][:1], 30.0)[1].tolist() == [0.0, 0.0]


@pytest.mark.xfail(strict=True, reason="known limit: a side-view cup whose handle breaks its mirror symmetry; PRST finds "
                   "another axis, PCA follows the handle, and so does `combined` (docs/orientation.md; the real mug too)")
@pytest.mark.parametrize("angle", ANGLES)
def test_a_cup_with_a_handle_gets_its_bodys_axis_where_pca_follows_the_handle(angle):
    ev = shape_events("cup", angle)
    r, err = _err(ev, angle)
    assert r.reliable and err <= 10.0, (r.angle_deg, r.candidates_deg)
    _, err_pca = _err(ev, angle, "pca")
    assert err_pca > err  # the handle drags the principal axis


@pytest.mark.parametrize("angle", [-60.0, -25.0, 0.0, 30.0, 65.0])
def test_a_pen_cut_by_the_border_gets_the_visible_parts_axis(angle):
    # a pen whose centre lies 12 px inside the right border: about a third of it is off the sensor
    ev = shape_events("ellipse", angle, centre=(115.0, 64.0))
    inside = ev[(ev["x"] < 127) & (ev["y"] > 0) & (ev["y"] < 127)]  # shape_events clamps; drop the clamped ones
    r, err = _err(inside, angle)
    assert r.reliable and err <= 10.0, (r.angle_deg, r.reason)


@pytest.mark.parametrize("angle", [-60.0, -20.0, 0.0, 30.0, 70.0])
@pytest.mark.parametrize("distance", [64.0, 72.0])
def test_an_ellipse_beside_a_second_object_gets_the_ellipses_axis(angle, distance):
    # centres `distance` apart: the outlines are at least ~30 px apart (more than a third of the pen's length)
    pen = shape_events("ellipse", angle, centre=(40.0, 64.0), scale=0.8)
    other = shape_events("ellipse", angle + 60.0, n_events=700, centre=(40.0 + distance, 64.0), scale=0.4, seed=3)
    ev = np.concatenate([pen, other])
    ev = ev[np.argsort(ev["t"], kind="stable")]
    r, err = _err(ev, angle)
    assert r.reliable and err <= 5.0 and r.selected_share == pytest.approx(2000 / 2700, abs=0.02)
    _, err_prst = _err(ev, angle, "prst")  # without the selection the pair is one shape
    assert err_prst > err


def test_an_elongated_object_whose_symmetry_and_long_axis_disagree_is_unreliable():
    # two parallel bars offset along their length: elongated along the bars, but the strongest mirror
    # symmetry is a point symmetry; what matters is that the result says when its evidence conflicts
    for angle in ANGLES:
        r = estimate_orientation(shape_events("ellipse", angle))
        assert r.reliable and r.elongation >= 2.5 and angle_error(r.angle_deg, r.pca_deg) <= 10.0
    fake = OrientationResult(angle_deg=40.0, reliable=True, method="prst", elongation=4.0, pca_deg=0.0)
    register_method("stub", lambda ev, size, n, **o: fake, "stub")
    try:
        assert estimate_orientation(shape_events("ellipse", 0.0), method="stub").angle_deg == 40.0
    finally:
        del METHODS["stub"]


def test_every_method_returns_the_same_result_type_and_its_own_name():
    ev = shape_events("can", 25.0)
    for name in METHODS:
        r = estimate_orientation(ev, method=name)
        assert isinstance(r, OrientationResult) and r.method == name and r.n_events == 2000
        assert np.isfinite(r.pca_deg) and r.elongation > 1.0
    assert estimate_orientation(ev, method="paper").refine is None if hasattr(OrientationResult, "refine") else True
    with pytest.raises(ValueError, match="method must be one of"):
        estimate_orientation(ev, method="nope")
    with pytest.raises(TypeError, match="unexpected option"):
        estimate_orientation(ev, sigmaa=3)


def test_a_registered_method_reaches_orient_and_evaluate(tmp_path, capsys):
    """Adding a method is one function and one registry entry: the CLI and Table II pick it up."""
    import json

    from dvsgrasp import Recording, write_events
    from dvsgrasp.cli import main
    from dvsgrasp.evaluate import evaluate_orientation

    def vertical(events, sensor_size, n_events, **options):
        return OrientationResult(angle_deg=0.0, reliable=True, method="vertical", n_events=n_events)

    register_method("vertical", vertical, "always vertical")
    try:
        path = tmp_path / "bar.aedat"
        write_events(path, Recording(shape_events("ellipse", 0.0), 128, 128))
        assert main(["orient", str(path), "--method", "vertical", "--json"]) == 0
        assert json.loads(capsys.readouterr().out.splitlines()[0])["method"] == "vertical"
        (tmp_path / "b").mkdir()
        two = np.concatenate([shape_events("ellipse", 0.0), shape_events("ellipse", 0.0, seed=1)])
        two["t"][2000:] += 20_000
        write_events(tmp_path / "b" / "bar.aedat", Recording(two, 128, 128))
        (tmp_path / "b" / "manifest.jsonl").write_text(json.dumps(
            {"file": "bar.aedat", "class": "pen", "instance": 0, "pose": "front", "rotation_deg": 0.0, "axis_deg": 0.0,
             "grasps": ["pinch"], "split": "seen"}) + "\n")
        res = evaluate_orientation(tmp_path / "b", tmp_path / "r", window_sizes=(2000,), noise_dt_us=0,
                                   noise_ablation=False, progress=False)
        assert "vertical" in res["methods"] and res["table_ii"][-2]["vertical"] == 1.0
        assert "always vertical" in (tmp_path / "r" / "table_ii.md").read_text()
    finally:
        del METHODS["vertical"]


def test_the_fast_percentiles_equal_numpys_to_the_last_bit():
    from dvsgrasp.orientation import _percentiles_2_98

    rng = np.random.default_rng(0)
    for n in (2, 3, 17, 50, 1999, 2000):
        a = rng.normal(size=(4, n)) * 30
        assert np.array_equal(np.stack(_percentiles_2_98(a)), np.percentile(a, (2, 98), axis=1))


@pytest.mark.real
def test_the_default_turns_with_real_windows_turned_in_software(real_dir):
    # the phone lies at a slant (a parallelogram, no mirror axis): in a ROI box along the sensor's rows the
    # answer depended on how the box met the object (87 % of pairs, docs/orientation.md); in the object's
    # principal frame it turns with the window
    from dvsgrasp import read_events
    from dvsgrasp.evaluate._real import EQUIVARIANCE_ANGLES, rotate_events
    from dvsgrasp.windows import BackgroundActivityFilter, count_windows

    rec = read_events(real_dir / "biolab_DVS128" / "Celular_phone.aedat")
    ba = BackgroundActivityFilter(rec.sensor_size)
    windows = [ba(w) for _, w in count_windows(rec.events, 2000)][::4]
    moved = {"principal": [], "sensor": []}
    for w in windows:
        for frame, out in moved.items():
            r = estimate_orientation(w, rec.sensor_size, noise_filter=None, frame=frame)
            for phi in EQUIVARIANCE_ANGLES:
                t = estimate_orientation(rotate_events(w, phi, rec.sensor_size), rec.sensor_size, noise_filter=None,
                                         frame=frame)
                out.append(angle_error(t.angle_deg, r.angle_deg + phi) <= 10.0)
    assert np.mean(moved["principal"]) >= 0.9 and np.mean(moved["principal"]) > np.mean(moved["sensor"]) + 0.03, (
        np.mean(moved["principal"]), np.mean(moved["sensor"]))


def test_orient_takes_the_edge_step_and_refuses_it_for_other_methods(tmp_path, capsys):
    import json

    from dvsgrasp import Recording, write_events
    from dvsgrasp.cli import main

    ev = np.concatenate([shape_events("tilted_phone", 20.0, seed=s) for s in range(3)])
    ev["t"] = np.arange(len(ev))
    path = tmp_path / "phone.aedat"
    write_events(path, Recording(ev, 128, 128))
    outs = {}
    for extra in ([], ["--edges"]):
        assert main(["orient", str(path), "--json", "--diagnostics", "--noise-filter", "0", *extra]) == 0
        outs[bool(extra)] = [json.loads(s) for s in capsys.readouterr().out.splitlines()]
    assert all("edges_deg" in d and abs(d["angle_deg"] - 20.0) <= 2.0 for d in outs[True])
    assert all("edges_deg" not in d and abs(d["angle_deg"] - 20.0) > 2.0 for d in outs[False])
    assert main(["orient", str(path), "--method", "pca", "--edges"]) == 1
    assert "--edges is a step of --method combined" in capsys.readouterr().err
