"""benchmarks/independent_shapes.py: its silhouettes carry the axis they claim, and its tally counts what it says."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from dvsgrasp.orientation import angle_error, estimate_orientation

pytest.importorskip("skimage", reason="the benchmark fills its polygons with scikit-image (the realism extra)")
_SPEC = importlib.util.spec_from_file_location(
    "independent_shapes", Path(__file__).resolve().parents[1] / "benchmarks" / "independent_shapes.py")
shapes = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(shapes)


@pytest.mark.parametrize("family", ["pen", "bottle", "remote", "spoon"])
@pytest.mark.parametrize("angle", [-70.0, -20.0, 35.0, 80.0])
def test_an_elongated_silhouettes_outline_lies_along_the_angle_it_is_drawn_at(family, angle):
    # PCA is right on clearly elongated outlines, so it checks the drawing's angle convention and its events
    rng = np.random.default_rng(3)
    ev = shapes.window(shapes.FAMILIES[family](rng), angle, 70.0, np.array([64.0, 64.0]), rng)
    assert len(ev) == shapes.N_EVENTS and ev["x"].min() >= 0 and ev["x"].max() < shapes.SENSOR
    r = estimate_orientation(ev, method="pca", noise_filter=shapes.NOISE_FILTER_US)
    assert angle_error(r.angle_deg, angle) <= 5.0


def test_a_cups_handle_lies_beside_its_body_on_either_side():
    rng = np.random.default_rng(0)
    sides = set()
    for _ in range(12):
        body, handle = shapes.cup(rng)
        side = np.sign(handle[:, 0].mean())
        sides.add(side)
        wall = np.abs(body[:, 0]).max()
        # the handle reaches out beyond the body's wall, within the body's height: across the body's axis (+y)
        assert (side * handle[:, 0]).max() > wall + 0.1 and np.ptp(handle[:, 1]) < np.ptp(body[:, 1])
    assert sides == {-1.0, 1.0}


def test_the_tally_counts_every_window_once_per_condition():
    res = shapes.run(per_shape=2, seed=1, methods=("pca",))
    assert set(res) == {"flat", "tilted", "border", "equivariance"}
    for cond in ("flat", "tilted", "border"):
        assert set(res[cond]) == set(shapes.FAMILIES) | {"all"}
        shares = [res[cond][f]["pca"] for f in shapes.FAMILIES]
        assert all(s in (0.0, 0.5, 1.0) for s in shares)  # two windows per family
        assert res[cond]["all"]["pca"] == pytest.approx(np.mean(shares))
    assert res["flat"]["pen"]["pca"] == 1.0
    eq = [res["equivariance"][f]["pca"] for f in shapes.FAMILIES]
    assert all(v is not None and 0.0 <= v <= 1.0 for v in eq)  # PCA commits to every flat window: each has a pair
    assert res["equivariance"]["pen"]["pca"] == 1.0
