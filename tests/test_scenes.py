"""Nothing to grasp: a window whose events cover the view shows a scene, abstains with the reason, and breaks the
approach (dvsgrasp.select coverage, dvsgrasp.pipeline)."""

from __future__ import annotations

import numpy as np
import pytest

from dvsgrasp.events import make_events
from dvsgrasp.io import read_events
from dvsgrasp.pipeline import Fuser, Pipeline, PipelineConfig, WindowDecision
from dvsgrasp.select import DEFAULT_MAX_COVERAGE, select_object
from _shapes import shape_events


def _texture(n: int = 2000, seed: int = 0, size: tuple[int, int] = (128, 128)) -> np.ndarray:
    """Events spread over the whole view, as a textured room fires them when the camera moves."""
    rng = np.random.default_rng(seed)
    return make_events(np.arange(n), rng.integers(0, size[0], n), rng.integers(0, size[1], n), rng.integers(0, 2, n))


def test_an_object_covers_little_of_the_view_and_a_textured_scene_most_of_it():
    obj = select_object(shape_events("rectangle", 30.0), (128, 128))
    assert obj.found and obj.reason == "" and 0.0 < obj.coverage < DEFAULT_MAX_COVERAGE
    scene = select_object(_texture(), (128, 128))
    assert not scene.found and scene.coverage > 0.9
    assert "no single object in view" in scene.reason and "%" in scene.reason
    # the check can be turned off, and the coverage does not depend on the sensor's size
    assert select_object(_texture(), (128, 128), max_coverage=1.0).found
    big = select_object(_texture(8000, size=(346, 260)), (346, 260))
    assert not big.found and big.coverage > 0.9


def _window(k, object_in_view=True, angle=30.0):
    scores = {"power": 0.02, "pinch": 0.99, "tripod": 0.02}
    if not object_in_view:
        return WindowDecision(k, k, k + 1, 2000, 2000, None, False, None, {}, 0.0, "no single object in view", False)
    return WindowDecision(k, k, k + 1, 2000, 2000, angle, True, "pinch", scores, 0.99)


def test_a_window_with_no_object_breaks_the_approach():
    # the three-window rule alone (the sequential rule would command on the first two confident windows)
    f = Fuser(PipelineConfig(min_windows=3, fuse_windows=5, min_evidence=None))
    # two object windows, then a scene: the next two object windows alone are not enough
    for k, seen in enumerate([True, True, False, True, True]):
        assert f.add(_window(k, seen)) is None
    final = f.final()
    assert not final.issued
    assert final.reason.startswith("no single object in view in 1 of 5 windows; only 2 usable window(s)")
    assert f.add(_window(5)) is not None and f.issued.windows == (3, 4, 5)


def test_the_pipeline_abstains_on_a_scene_and_its_json_says_why():
    ev = np.concatenate([_texture(2000, seed=s) for s in range(6)])
    ev["t"] = np.arange(len(ev))
    pipe = Pipeline((128, 128), config=PipelineConfig(noise_filter=False))
    windows = pipe.feed(ev)
    assert len(windows) == 6 and all(not w.object_in_view and w.grasp is None for w in windows)
    j = windows[0].to_json()
    assert j["object_in_view"] is False and j["scores"] is None and "no single object" in j["reason"]
    d = pipe.finish()
    assert not d.issued and d.reason == "no single object in view in 6 of 6 windows"


def test_a_clean_object_recording_is_never_flagged(pen_recording_path):
    rec = read_events(pen_recording_path)
    pipe = Pipeline(rec.sensor_size)
    windows = pipe.feed(rec.events)
    assert windows and all(w.object_in_view for w in windows)
    assert pipe.finish().issued


@pytest.mark.parametrize("path", ["aestream/davis.aedat4", "expelliarmus/evt3_sample.raw",
                                  "event-vision-library/faces_easy_0001.bin"])
def test_a_room_a_street_and_a_face_get_no_command(real_dir, path):
    rec = read_events(real_dir / path)
    pipe = Pipeline(rec.sensor_size)
    windows = pipe.feed(rec.events)
    d = pipe.finish()
    assert not d.issued and pipe.commands == []
    n_scene = sum(not w.object_in_view for w in windows)
    assert n_scene > len(windows) / 2 and d.reason.startswith(f"no single object in view in {n_scene} of")
