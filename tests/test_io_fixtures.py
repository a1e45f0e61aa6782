"""The committed fixture files read back to the events that made them (guards the on-disk formats)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import dvsgrasp
from dvsgrasp.events import make_events

FIXTURES = Path(__file__).resolve().parent / "fixtures"


def tiny_bar_events(n: int = 1500, seed: int = 7) -> np.ndarray:
    """A bar through (64, 64) at 30° from +y (top leaning left), ON on one side and OFF on the other, plus noise."""
    rng = np.random.default_rng(seed)
    theta = np.radians(30.0)
    s = rng.uniform(-40, 40, n)
    side = rng.integers(0, 2, n)
    off = np.where(side == 1, 1.5, -1.5) + rng.normal(0, 0.5, n)
    x = 64 - s * np.sin(theta) + off * np.cos(theta)
    y = 64 + s * np.cos(theta) + off * np.sin(theta)
    noise = rng.random(n) < 0.05
    x[noise], y[noise] = rng.uniform(0, 128, noise.sum()), rng.uniform(0, 128, noise.sum())
    t = 1_000 + np.cumsum(rng.integers(0, 40, n))
    return make_events(t, np.clip(np.rint(x), 0, 127), np.clip(np.rint(y), 0, 127), side)


@pytest.mark.parametrize("name, fmt", [("dvs128_bar30.aedat", "aedat2"), ("dvs128_bar30.npz", "npz"),
                                       ("dvs128_bar30.csv", "csv")])
def test_fixture_reads_back(name, fmt):
    path = FIXTURES / name
    rec = dvsgrasp.read_events(path)
    assert rec.format == fmt and rec.sensor_size == (128, 128)
    np.testing.assert_array_equal(rec.events, tiny_bar_events())


def test_fixture_header_is_jaer_style():
    head = (FIXTURES / "dvs128_bar30.aedat").read_bytes()[:600].decode("latin-1")
    assert head.startswith("#!AER-DAT2.0\r\n# This is a raw AE data file")
    assert "# AEChip: ch.unizh.ini.jaer.chip.retina.DVS128\r\n" in head


if __name__ == "__main__":  # regenerate: python tests/test_io_fixtures.py
    rec = dvsgrasp.Recording(tiny_bar_events(), 128, 128)
    for name in ("dvs128_bar30.aedat", "dvs128_bar30.npz", "dvs128_bar30.csv"):
        dvsgrasp.write_events(FIXTURES / name, rec)
