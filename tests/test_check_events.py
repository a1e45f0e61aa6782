"""One type check for every public function that takes events (``dvsgrasp.events.check_events``)."""

import doctest

import numpy as np
import pytest

import dvsgrasp.events
import dvsgrasp.grasp
import dvsgrasp.viz
from dvsgrasp.errors import CorruptDataError, FormatError
from dvsgrasp.events import check_events, make_events


def _bad():
    return np.zeros((5, 4))


@pytest.mark.parametrize("call", [
    lambda ev: dvsgrasp.estimate_orientation(ev),
    lambda ev: dvsgrasp.roi.roi_frame(ev),
    lambda ev: list(dvsgrasp.windows.count_windows(ev, 10)),
    lambda ev: dvsgrasp.windows.background_activity_filter(ev, (128, 128)),
    lambda ev: dvsgrasp.windows.BackgroundActivityFilter((128, 128)).mask(ev),
    lambda ev: dvsgrasp.grasp.grasp_input(ev, 0.0),
    lambda ev: dvsgrasp.Pipeline((128, 128), model=_Const()).feed(ev),
    lambda ev: dvsgrasp.viz.event_frame_rgb(ev, (128, 128)),
    lambda ev: dvsgrasp.events.validate_events(ev),
], ids=["estimate_orientation", "roi_frame", "count_windows", "background_activity_filter",
        "BackgroundActivityFilter", "grasp_input", "Pipeline.feed", "event_frame_rgb", "validate_events"])
def test_every_public_function_refuses_a_foreign_array_with_one_error(call):
    with pytest.raises(FormatError, match=r"expected an event array \(EVENT_DTYPE\) or a Recording, got float64"):
        call(_bad())


class _Const:
    input_kwargs: dict = {}

    def predict(self, x):
        return np.full((len(x), 3), 0.5, dtype=np.float32)


def test_coordinates_outside_the_sensor_are_corrupt_data_named_by_event():
    ev = make_events([0, 1, 2], [3, 40, 5], [3, 3, 3], [1, 0, 1])
    for call in (lambda: dvsgrasp.grasp.grasp_input(ev, 0.0, sensor_size=(32, 32)),
                 lambda: dvsgrasp.windows.BackgroundActivityFilter((32, 32)).mask(ev),
                 lambda: dvsgrasp.events.validate_events(ev, (32, 32))):
        with pytest.raises(CorruptDataError, match=r"event 1 at \(x=40, y=3\) lies outside the 32x32 sensor"):
            call()
    arr, size = check_events(dvsgrasp.Recording(ev, 64, 64), within_sensor=True)
    assert arr is ev and size == (64, 64)  # a Recording brings its own size, which passes


def test_the_docstring_example():
    assert doctest.testmod(dvsgrasp.events, raise_on_error=False).failed == 0
