"""Analytic shapes at known angles: PRST+NDIST recovers their grasp axis (the shapes: ``_shapes.py``)."""

from __future__ import annotations

import pytest

from _shapes import shape_events
from dvsgrasp.orientation import angle_error, estimate_orientation


SHAPES = ["ellipse", "rectangle", "can", "triangle", "spoon"]


@pytest.mark.parametrize("shape", SHAPES)
@pytest.mark.parametrize("angle", [-85.0, -60.0, -32.5, -10.0, 0.0, 17.0, 45.0, 72.5])
def test_prst_recovers_the_grasp_axis_of_analytic_shapes(shape, angle):
    res = estimate_orientation(shape_events(shape, angle), method="prst")
    assert res.reliable, res.reason
    assert angle_error(res.angle_deg, angle) <= 5.0, (res.angle_deg, res.candidates_deg, res.wd, res.edge_ok)
