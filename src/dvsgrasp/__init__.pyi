"""Type stub of the public API: the names `dvsgrasp/__init__.py` imports lazily, for type checkers."""

from ._version import __version__ as __version__
from .errors import (
    CorruptDataError as CorruptDataError,
    DvsGraspError as DvsGraspError,
    EventOrderError as EventOrderError,
    FormatError as FormatError,
    ModelError as ModelError,
    TruncatedDataWarning as TruncatedDataWarning,
)
from .events import (
    EVENT_DTYPE as EVENT_DTYPE,
    Recording as Recording,
    as_events as as_events,
    check_events as check_events,
    make_events as make_events,
    summarize as summarize,
    validate_events as validate_events,
)
from .io import (
    read_events as read_events,
    write_events as write_events,
    iter_windows as iter_windows,
    iter_chunks as iter_chunks,
    detect_format as detect_format,
)
from .windows import (
    count_windows as count_windows,
    time_windows as time_windows,
    background_activity_filter as background_activity_filter,
    hot_pixel_mask as hot_pixel_mask,
)
from .roi import (
    roi_frame as roi_frame,
)
from .orientation import (
    estimate_orientation as estimate_orientation,
    OrientationResult as OrientationResult,
)
from .grasp import (
    GRASPS as GRASPS,
    TABLE_I as TABLE_I,
    load_model as load_model,
    grasp_input as grasp_input,
    GraspModel as GraspModel,
)
from .pipeline import (
    Pipeline as Pipeline,
    Decision as Decision,
)
from .hand import (
    HandController as HandController,
    SimulatedHand as SimulatedHand,
    UdpHand as UdpHand,
)
from .select import (
    select_object as select_object,
)
from .chain import (
    WindowChain as WindowChain,
)
from .labels import (
    read_labels as read_labels,
)

__all__: list[str]
