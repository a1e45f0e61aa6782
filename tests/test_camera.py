"""The live-camera code path, exercised by playing a recorded AEDAT 4 file through dv-processing."""

import numpy as np
import pytest

pytest.importorskip("dv_processing")

from dvsgrasp.camera import iter_source, open_source  # noqa: E402
from dvsgrasp.errors import DvsGraspError  # noqa: E402


def test_recorded_file_through_the_camera_path(real_dir, reference_decodes):
    path = real_dir / "tonic" / "sample.aedat4"
    ref = next(r for r in reference_decodes if r["file"] == "tonic/sample.aedat4" and r["decoder"].startswith("dv-processing"))
    chunks = list(iter_source(open_source(str(path))))
    assert len(chunks) > 1  # it really streams batch by batch
    ev = np.concatenate([c.events for c in chunks])
    assert chunks[0].sensor_size == (320, 240)
    assert len(ev) == ref["n"]
    assert int(ev["t"][0]) == ref["t_first"] and int(ev["t"][-1]) == ref["t_last"]
    assert int(ev["p"].sum()) == ref["n_on"]
    assert (int(ev["x"].min()), int(ev["x"].max())) == tuple(ref["x"])
    # y up: the file's row r becomes y = height - 1 - r
    assert (int(ev["y"].min()), int(ev["y"].max())) == (239 - ref["y"][1], 239 - ref["y"][0])


def test_missing_source_is_a_clear_error(tmp_path):
    with pytest.raises(FileNotFoundError):
        open_source(str(tmp_path / "nope.aedat4"))
    bad = tmp_path / "bad.aedat4"
    bad.write_bytes(b"not an aedat4 file at all")
    with pytest.raises(DvsGraspError, match="cannot open event source"):
        open_source(str(bad))
