"""dvsgrasp — wrist orientation and grasp type for an upper-limb prosthesis from a DVS camera.

The stages follow the paper, and data flows one way down them::

    io → windows → roi → orientation → grasp → pipeline → hand

with :mod:`dvsgrasp.simulate` (the open benchmark) and :mod:`dvsgrasp.evaluate` (Tables II and III)
beside the line. The public API is gathered here; submodules are imported on first use so that
``import dvsgrasp`` stays fast and light (no matplotlib, no onnxruntime until needed).
"""

from __future__ import annotations

from ._lazy import lazy_loader
from ._version import __version__
from .errors import (
    CorruptDataError,
    DvsGraspError,
    EventOrderError,
    FormatError,
    ModelError,
    TruncatedDataWarning,
)
from .events import (
    EVENT_DTYPE,
    Recording,
    as_events,
    check_events,
    make_events,
    summarize,
    validate_events,
)

# public name -> submodule that defines it (imported lazily, on first attribute access)
_LAZY = {
    # event I/O
    "read_events": "io",
    "write_events": "io",
    "iter_windows": "io",
    "iter_chunks": "io",
    "detect_format": "io",
    # windows, noise filter and ROI
    "count_windows": "windows",
    "time_windows": "windows",
    "background_activity_filter": "windows",
    "hot_pixel_mask": "windows",
    "roi_frame": "roi",
    # orientation
    "estimate_orientation": "orientation",
    "OrientationResult": "orientation",
    # grasp
    "GRASPS": "grasp",
    "TABLE_I": "grasp",
    "load_model": "grasp",
    "grasp_input": "grasp",
    "GraspModel": "grasp",
    # pipeline and hand
    "Pipeline": "pipeline",
    "Decision": "pipeline",
    "HandController": "hand",
    "SimulatedHand": "hand",
    "UdpHand": "hand",
    # labelled real windows, object selection, scale-out
    "select_object": "select",
    "WindowChain": "chain",
    "read_labels": "labels",
}

__all__ = [
    "__version__",
    "EVENT_DTYPE",
    "Recording",
    "as_events",
    "check_events",
    "make_events",
    "summarize",
    "validate_events",
    "DvsGraspError",
    "FormatError",
    "CorruptDataError",
    "EventOrderError",
    "ModelError",
    "TruncatedDataWarning",
    *_LAZY,
]


__getattr__, __dir__ = lazy_loader(__name__, _LAZY, globals(), __all__)
