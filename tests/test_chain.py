"""The window chain (dvsgrasp.chain): one implementation of the stages, used by the pipeline and the data set."""

from __future__ import annotations

import doctest

import numpy as np
import pytest

import dvsgrasp.chain
from dvsgrasp.chain import WindowChain
from dvsgrasp.events import make_events
from dvsgrasp.pipeline import Pipeline, PipelineConfig
from dvsgrasp.simulate import simulate_recording
from _shapes import shape_events


def test_the_docstring_examples_run():
    assert doctest.testmod(dvsgrasp.chain, raise_on_error=False).failed == 0


def test_the_grasp_input_shows_the_object_not_a_stray_blob():
    obj = shape_events("rectangle", 20.0, centre=(50.0, 64.0), scale=0.6)
    blob = make_events(np.arange(300) + 0.5, np.full(300, 120), np.tile(np.arange(100, 115), 20), np.ones(300))
    both = np.concatenate([obj, blob])
    both = both[np.argsort(both["t"], kind="stable")]
    chain = WindowChain((128, 128), noise_filter=False)
    alone, joined = chain(obj), chain(both)
    assert len(joined.events) == len(obj) and joined.selection.found
    assert joined.orientation.angle_deg == pytest.approx(alone.orientation.angle_deg, abs=1e-9)
    np.testing.assert_array_equal(joined.input, alone.input)


def test_a_scene_has_no_orientation_and_no_input():
    rng = np.random.default_rng(0)
    ev = make_events(np.arange(3000), rng.integers(0, 128, 3000), rng.integers(0, 128, 3000), np.ones(3000))
    r = WindowChain((128, 128), noise_filter=False)(ev)
    assert not r.selection.found and r.orientation is None and r.input is None
    assert r.reason.startswith("no single object in view")


def test_the_pipeline_decides_from_the_chains_results():
    rec = simulate_recording("fork", 0, "front", 40.0, seed=3, min_events=8000)
    model = _Echo()
    pipe = Pipeline(rec.sensor_size, PipelineConfig(), model=model)
    windows = pipe.feed(rec.events)
    chain = WindowChain(rec.sensor_size)
    mine = [r for _, _, r in chain.windows(rec.events, 2000)]
    assert len(mine) == len(windows) >= 4
    for w, r in zip(windows, mine):
        assert w.reliable == r.orientation.reliable
        if w.reliable:
            assert w.angle_deg == pytest.approx(round(r.orientation.angle_deg, 3))
    # the model saw exactly the chain's inputs
    seen = [x for x in model.inputs]
    expect = [r.input for r in mine if r.input is not None]
    assert len(seen) == len(expect) and all(np.array_equal(a[0], b) for a, b in zip(seen, expect))


class _Echo:
    """A stand-in model that records its inputs."""

    input_kwargs: dict = {}

    def __init__(self) -> None:
        self.inputs: list[np.ndarray] = []

    def predict(self, x: np.ndarray) -> np.ndarray:
        self.inputs.append(np.array(x))
        return np.array([[0.1, 0.9, 0.2]])
