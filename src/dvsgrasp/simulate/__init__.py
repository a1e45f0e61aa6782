"""The open benchmark: a DVS pixel model, the paper's 20 household objects, and the wrist's motion.

- :class:`SensorConfig`, :class:`DvsSensor`, :func:`simulate_events` — the DVS128 pixel model
  (log intensity, finite bandwidth, mismatched ON/OFF thresholds, refractory period, background
  activity and hot pixels): intensity frames in, events out.
- :data:`CLASSES`, :func:`render_object` — the 20 classes of Table I as parametric 2-D objects,
  several instances each, front and back poses, grasp axis along +y.
- :class:`MotionConfig`, :func:`simulate_recording` — one recording of an object seen from the wrist
  of an approaching, turning hand.
- :data:`SCENES`, :class:`ClutterConfig`, :func:`compose_scene` — cluttered scenes: other objects, the table's
  edge and texture, a hand holding the target, the distance (``dvsgrasp synth --scene``).
- :func:`build_benchmark` — the seeded benchmark: AEDAT 2.0 files and ``manifest.jsonl``
  (``dvsgrasp synth``).

See ``docs/simulator.md`` for the model and ``docs/realism.md`` for its comparison with a real DVS128.
"""

from ._clutter import HELD, SCENES, ClutterConfig, compose_scene
from ._dataset import (MANIFEST, WINDOW_EVENTS, build_benchmark, read_manifest, read_target_events, rotations,
                       save_contact_sheet)
from ._objects import (AXIS_DEFINITION, CLASSES, DEFAULT_FOCAL_PX, GRASPS_BY_CLASS, POSES, REVOLVED, SLAB_THICKNESS,
                       UNSEEN_CLASSES,
                       ObjectTexture, render_object, solid_texture, tilt_texture)
from ._scene import MAX_APPROACH_GROWTH, MotionConfig, recording_seed, simulate_recording, wrap_angle
from ._sensor import DvsSensor, SensorConfig, merge_with_refractory, simulate_events

__all__ = [
    "SensorConfig",
    "DvsSensor",
    "simulate_events",
    "merge_with_refractory",
    "CLASSES",
    "GRASPS_BY_CLASS",
    "UNSEEN_CLASSES",
    "AXIS_DEFINITION",
    "POSES",
    "ObjectTexture",
    "render_object",
    "tilt_texture",
    "solid_texture",
    "SLAB_THICKNESS",
    "REVOLVED",
    "DEFAULT_FOCAL_PX",
    "MotionConfig",
    "MAX_APPROACH_GROWTH",
    "simulate_recording",
    "recording_seed",
    "wrap_angle",
    "build_benchmark",
    "SCENES",
    "HELD",
    "ClutterConfig",
    "compose_scene",
    "read_manifest",
    "read_target_events",
    "rotations",
    "save_contact_sheet",
    "MANIFEST",
    "WINDOW_EVENTS",
]
