"""Shared fixtures. Tests that read the real recordings skip, with the reason, when they are absent."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

# The real recordings live beside the repository (CI has them; a user's machine usually does not).
REAL_DIR = Path(os.environ.get("DVSGRASP_REAL_DATA", Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "real")).resolve()


@pytest.fixture(scope="session")
def real_dir() -> Path:
    if not REAL_DIR.is_dir():
        pytest.skip(f"real recordings not found at {REAL_DIR} (set DVSGRASP_REAL_DATA to their folder)")
    return REAL_DIR


@pytest.fixture(scope="session")
def reference_decodes(real_dir: Path) -> list[dict]:
    """The lines of reference_decodes.jsonl: what independent decoders report for each real file."""
    with open(real_dir / "reference_decodes.jsonl") as f:
        return [json.loads(line) for line in f if line.strip()]


@pytest.fixture(scope="session")
def pen_recording_path(real_dir: Path) -> Path:
    """The short real DVS128 recording of a pen held at changing angles."""
    return real_dir / "colleenpamchen_jAER" / "DVS128-2017-03-21-short.aedat"


@pytest.fixture(params=["compiled", "numpy"])
def accel(request):
    """Run the test once on the compiled loops (dvsgrasp._accel; skipped where they were not built) and once on
    numpy's: the two must give the same answers."""
    from dvsgrasp import _accel

    if request.param == "compiled" and not _accel.BUILT:
        pytest.skip("the optional compiled loops were not built (no C compiler at install time)")
    before = _accel.use(request.param == "compiled")
    yield request.param
    _accel.use(before)
