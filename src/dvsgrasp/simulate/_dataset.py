"""Build the open benchmark: every class × instance × pose × wrist rotation as one AEDAT 2.0 file.

Layout of ``OUT_DIR``::

    OUT_DIR/
      <class>/<class>_i<instance>_<pose>_r<rotation>.aedat    one jAER DVS128 AEDAT 2.0 file per recording
      benchmark.json                                         how it was built (seed, parameters, counts)
      manifest.jsonl                                         one JSON object per recording, written LAST

``manifest.jsonl`` is written to a temporary name and renamed when every recording is on disk, so
its existence means the data set is complete. Each line has the keys ``file`` (relative to
``OUT_DIR``), ``class``, ``instance``, ``pose``, ``rotation_deg``, ``axis_deg`` (ground-truth grasp
axis: degrees from +y, counter-clockwise positive, in [−90, 90)), ``grasps`` (sorted Table I set),
``split`` (``"seen"``/``"unseen"``), ``seed``, ``n_events`` and ``duration_us``.
"""

from __future__ import annotations

import json
import os
import time
import warnings
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np

from .._version import __version__
from ..executor import map_tasks
from ..windows import DEFAULT_WINDOW
from ._clutter import HELD, SCENES, ClutterConfig, _object, compose_scene
from ._objects import (CLASSES, DEFAULT_FOCAL_PX, GRASPS_BY_CLASS, POSES, UNSEEN_CLASSES, ObjectTexture, solid_texture,
                       tilt_texture)
from ._scene import MotionConfig, simulate_recording, wrap_angle
from ._sensor import SensorConfig

__all__ = ["build_benchmark", "rotations", "read_manifest", "MANIFEST_FIELDS", "read_target_events", "save_contact_sheet", "MANIFEST",
           "WINDOW_EVENTS", "TARGET_SUFFIX"]

MANIFEST = "manifest.jsonl"
#: The largest apparent-size factor ``size_range`` takes (×10: a tenth of the distance; the object fills the view).
MAX_SIZE_FACTOR = 10.0
#: The range of hand-speed factors ``speed_range`` accepts: ×0.01 (1.4 px/s, far slower than any real approach)
#: to ×5 (700 px/s r.m.s., its peaks about a pixel per frame: the 1 kHz frames would skip pixels beyond).
SPEED_FACTOR_LIMITS = (0.01, 5.0)
#: The times to contact ``approach_range`` accepts, seconds: a reach of 40 cm at 3 m/s (0.13 s, a snatch) to one
#: at 1 cm/s (40 s, a hand that hardly moves in).
TIME_TO_CONTACT_LIMITS = (0.1, 40.0)
#: The paper's constant event window, used to size each recording (≥ ``min_windows`` full windows).
WINDOW_EVENTS = DEFAULT_WINDOW


def rotations(step_deg: float = 5.0) -> list[float]:
    """Wrist rotations from −90° to 90° inclusive (when ``step_deg`` divides 180) in ``step_deg`` steps.

    Raises
    ------
    ValueError
        ``step_deg`` not in (0, 180].
    """
    if not 0 < step_deg <= 180:
        raise ValueError(f"rotation step must be in (0, 180] degrees, got {step_deg}")
    n = int(np.floor(180.0 / step_deg + 1e-9))
    return [round(-90.0 + i * step_deg, 6) for i in range(n + 1)]


def _file_name(name: str, instance: int, pose: str, rot: float) -> str:
    r = f"{int(rot):+04d}" if float(rot).is_integer() else f"{rot:+06.1f}".replace(".", "p")
    return f"{name}/{name}_i{instance}_{pose}_r{r}.aedat"


#: A scene's per-event truth beside its recording: ``np.packbits`` of "this event lies on the target".
TARGET_SUFFIX = ".target.npy"


def read_target_events(dataset_dir: str | os.PathLike[str], row: dict[str, Any]) -> np.ndarray | None:
    """Per event of a scene recording: does it lie on the target? None for a clean recording (all of them do)."""
    scene = row.get("scene")
    if not scene:
        return None
    bits = np.load(Path(dataset_dir) / scene["target_file"], allow_pickle=False)
    return np.unpackbits(bits, count=int(row["n_events"])).astype(bool)


#: The creation time every simulated recording's AEDAT header states (2000-01-01T00:00:00Z, in ms).
CREATION_TIME_MS = 946_684_800_000


def _task(args: tuple) -> tuple[list[dict[str, Any]], np.ndarray | None]:
    """Simulate and write all rotations of one (class, instance, pose); return manifest rows + a preview."""
    from ..io import write_events  # imported here: the worker processes import the package lazily
    from ..viz import event_frame_rgb

    (out_dir, name, instance, pose, rots, seed, sensor, motion0, min_events, preview_rot, scene, clutter, tilt, solid,
     size_range, speed_range, approach_range) = args
    texture = _object(name, instance, pose, seed)  # the scenes' renderer caches it too: rendered once per worker
    rows = []
    preview = None
    for rot in rots:
        contents = None
        size = speed = ttc = None
        motion = motion0
        if size_range is not None:
            size = _log_uniform(9, size_range, seed, name, instance, pose, rot)
            motion = _scaled(motion, size)
        if speed_range is not None:
            speed = _log_uniform(10, speed_range, seed, name, instance, pose, rot)
            motion = replace(motion, speed_px_s=motion.speed_px_s * speed)
        if approach_range is not None:
            ttc = _log_uniform(11, approach_range, seed, name, instance, pose, rot)
            motion = replace(motion, time_to_contact_s=ttc)
        tilted, axis = None, wrap_angle(rot)
        if scene != "clean" and (scene != "mixed" or _scene_rng(seed, name, instance, pose, rot).random() < 0.5):
            rng = _scene_rng(seed, name, instance, pose, rot)
            rng.random()  # the draw that chose the scene kind for "mixed": the same stream either way
            tex, target, contents = compose_scene(name, instance, pose, seed, rng, clutter)
            if scene == "held":
                contents["scene"] = "held"
            if tilt:
                tilted, tex, off, target = _tilt(tex, tilt, seed, name, instance, pose, rot, target)
                axis = wrap_angle(rot + off)
            m = _scaled(motion, contents["scale"])  # the scene's distance scales the wrist's range of distances
            rec = simulate_recording(name, instance, pose, rot, seed, min_events=min_events, sensor=sensor,
                                     motion=m, texture=tex, target_mask=target)
            on = rec.meta.pop("target_events")
            contents.update(_window_truth(rec.events, on))
            # per event: on the target or not, as packed bits beside the recording (a few hundred bytes)
            side = _file_name(name, instance, pose, rot).replace(".aedat", TARGET_SUFFIX)
            (Path(out_dir) / side).parent.mkdir(parents=True, exist_ok=True)
            np.save(Path(out_dir) / side, np.packbits(on))
            contents["target_file"] = side
        else:
            tex = texture
            if tilt:
                tilted, tex, off, _ = _tilt(texture, tilt, seed, name, instance, pose, rot, solid=solid)
                axis = wrap_angle(rot + off)
            rec = simulate_recording(name, instance, pose, rot, seed, min_events=min_events, sensor=sensor,
                                     motion=motion, texture=tex)
        rel = _file_name(name, instance, pose, rot)
        path = Path(out_dir) / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".tmp")
        # a fixed creation time in the header: the same seed gives the same bytes, wherever and whenever built
        write_events(tmp, replace(rec, meta={**rec.meta, "creation_time_ms": CREATION_TIME_MS}), format="aedat2")
        os.replace(tmp, path)
        if rot == preview_rot:
            w = rec.events[WINDOW_EVENTS : 2 * WINDOW_EVENTS]  # the second window: the pixels have settled
            preview = event_frame_rgb(w, rec.sensor_size)
        rows.append({
            "file": rel,
            "class": name,
            "instance": int(instance),
            "pose": pose,
            "rotation_deg": float(rot),
            "axis_deg": axis,
            "grasps": sorted(GRASPS_BY_CLASS[name]),
            "split": "unseen" if name in UNSEEN_CLASSES else "seen",
            "seed": int(seed),
            "n_events": int(len(rec.events)),
            "duration_us": int(rec.meta["duration_us"]),
            **({"scene": contents} if contents is not None else {}),
            **({"tilt": tilted} if tilted is not None else {}),
            **({"size": round(size, 4)} if size is not None else {}),
            **({"speed": round(speed, 4)} if speed is not None else {}),
            **({"time_to_contact_s": round(ttc, 4)} if ttc is not None else {}),
        })
    return rows, preview


def _scaled(motion: MotionConfig, k: float) -> MotionConfig:
    """``motion`` seen from 1/k of its distance: its range of initial scales times k."""
    return replace(motion, scale_range=(motion.scale_range[0] * k, motion.scale_range[1] * k))


def _log_uniform(stream: int, bounds: tuple[float, float], seed: int, name: str, instance: int, pose: str,
                 rot: float) -> float:
    """One recording's factor, log-uniform in ``bounds``, drawn from random stream ``stream`` of its own, so that
    the other streams, and with them a build without it, are unchanged: 9 the apparent size (a distance ratio: ×2
    is half as far), 10 the hand's speed, 11 the reach's time to contact."""
    lo, hi = bounds
    return float(np.exp(_recording_stream(stream, seed, name, instance, pose, rot).uniform(np.log(lo), np.log(hi))))


def _tilt(texture: ObjectTexture, max_deg: float, seed: int, name: str, instance: int, pose: str, rot: float,
          mask: np.ndarray | None = None, solid: bool = False) -> tuple[dict[str, Any], ObjectTexture, float, np.ndarray | None]:
    """One recording's out-of-plane tilt (uniform in ±``max_deg`` about a line at a uniform angle), drawn from its
    own stream so that the other streams, and with them a build without tilt, are unchanged. ``solid``: the object
    drawn as a solid through a pinhole (:func:`~dvsgrasp.simulate.solid_texture`) instead of a flat drawing turned
    orthographically (:func:`~dvsgrasp.simulate.tilt_texture`); the same draws either way."""
    rng = _recording_stream(8, seed, name, instance, pose, rot)
    tilt_deg, line_deg = float(rng.uniform(-max_deg, max_deg)), float(rng.uniform(-90.0, 90.0))
    row: dict[str, Any] = {"tilt_deg": round(tilt_deg, 3), "tilt_axis_deg": round(line_deg, 3)}
    if solid:
        tex, off, depth = solid_texture(name, instance, pose, seed, tilt_deg, line_deg, oversample=texture.oversample)
        return {**row, "solid": True, "thickness_px": round(depth, 3), "focal_px": DEFAULT_FOCAL_PX}, tex, off, None
    tex, off, mask = tilt_texture(texture, tilt_deg, line_deg, mask)
    return row, tex, off, mask


def _recording_stream(stream: int, seed: int, name: str, instance: int, pose: str, rot: float) -> np.random.Generator:
    """Random stream number ``stream`` of one recording (a pure function of its identity and the number)."""
    return np.random.default_rng([int(seed), int(stream), CLASSES.index(name), int(instance), int(pose == "back"),
                                  int(round(rot * 1000)) + 10**6])


def _scene_rng(seed: int, name: str, instance: int, pose: str, rot: float) -> np.random.Generator:
    """The stream a recording's scene is drawn from (the clean recording's motion and noise are another)."""
    return _recording_stream(7, seed, name, instance, pose, rot)


def _window_truth(events: np.ndarray, on_target: np.ndarray) -> dict[str, Any]:
    """Per 2000-event window: the share of its events on the target and the target's box (2–98 % of its events,
    inclusive sensor pixels x0, y0, x1, y1; None when the window holds fewer than 20 target events)."""
    shares, boxes = [], []
    for k in range(len(events) // WINDOW_EVENTS):
        sl = slice(k * WINDOW_EVENTS, (k + 1) * WINDOW_EVENTS)
        w, on = events[sl], on_target[sl]
        shares.append(round(float(on.mean()), 4))
        if on.sum() >= 20:
            x, y = w["x"][on], w["y"][on]
            boxes.append([int(np.percentile(x, 2)), int(np.percentile(y, 2)), int(np.percentile(x, 98)),
                          int(np.percentile(y, 98))])
        else:
            boxes.append(None)
    return {"target_share": shares, "target_box": boxes}


def check_options(classes: Sequence[str] | None, instances: int, rotation_step: float, min_windows: int, scene: str,
                  tilt_deg: float, solid: bool, size_range: tuple[float, float] | None,
                  speed_range: tuple[float, float] | None, approach_range: tuple[float, float] | None = None
                  ) -> tuple[list[str], tuple[float, float] | None, tuple[float, float] | None,
                             tuple[float, float] | None, list[float]]:
    """:func:`build_benchmark`'s checks of its options, written once (``dvsgrasp synth`` calls them before it builds
    and names its flags in the message); returns the classes, the three ranges as floats and the rotations.

    Raises
    ------
    ValueError
        The first option that is out of its range, named as the parameter.
    """
    if scene not in SCENES:
        raise ValueError(f"scene must be one of {SCENES}, got {scene!r}")
    classes = list(CLASSES if not classes else classes)
    for c in classes:
        if c not in CLASSES:
            raise ValueError(f"unknown object class {c!r}; the classes are: {', '.join(CLASSES)}")
    if instances < 1:
        raise ValueError(f"instances must be >= 1, got {instances}")
    if min_windows < 1:
        raise ValueError(f"min_windows must be >= 1, got {min_windows}")
    if not 0.0 <= tilt_deg <= 80.0:
        raise ValueError(f"tilt_deg must lie in [0, 80], got {tilt_deg}")
    if solid and (not tilt_deg or scene != "clean"):
        raise ValueError("solid needs tilt_deg > 0 and the clean scene (a scene's drawing is not one body)")
    if size_range is not None:
        if len(size_range) != 2 or not 0.0 < float(size_range[0]) <= float(size_range[1]) <= MAX_SIZE_FACTOR:
            raise ValueError(f"size_range must be (lo, hi) with 0 < lo <= hi <= {MAX_SIZE_FACTOR:g}, got {size_range}")
        if scene != "clean":
            raise ValueError("size_range needs the clean scene (a scene draws its own distance, and its canvas covers "
                             "the view only at that distance)")
        size_range = (float(size_range[0]), float(size_range[1]))
    if speed_range is not None:
        lo, hi = SPEED_FACTOR_LIMITS
        if len(speed_range) != 2 or not lo <= float(speed_range[0]) <= float(speed_range[1]) <= hi:
            raise ValueError(f"speed_range must be (lo, hi) with {lo:g} <= lo <= hi <= {hi:g}, got {speed_range}")
        speed_range = (float(speed_range[0]), float(speed_range[1]))
    if approach_range is not None:
        lo, hi = TIME_TO_CONTACT_LIMITS
        if len(approach_range) != 2 or not lo <= float(approach_range[0]) <= float(approach_range[1]) <= hi:
            raise ValueError(f"approach_range must be (lo, hi) seconds with {lo:g} <= lo <= hi <= {hi:g}, "
                             f"got {approach_range}")
        # a reach only brings the scene nearer: its canvas, which covers the view at the scene's distance, covers it
        # all the more once the image has grown (unlike size_range, which also takes it farther)
        approach_range = (float(approach_range[0]), float(approach_range[1]))
    rots = rotations(rotation_step)
    return classes, size_range, speed_range, approach_range, rots


def build_benchmark(
    out_dir: str | os.PathLike[str],
    seed: int = 0,
    classes: Sequence[str] | None = None,
    instances: int = 3,
    rotation_step: float = 5.0,
    workers: int | None = None,
    *,
    min_windows: int = 4,
    contact_sheet: str | os.PathLike[str] | None = None,
    sensor: SensorConfig | None = None,
    motion: MotionConfig | None = None,
    progress: bool = True,
    scheduler: str = "processes",
    scene: str = "clean",
    clutter: ClutterConfig | None = None,
    tilt_deg: float = 0.0,
    solid: bool = False,
    size_range: tuple[float, float] | None = None,
    speed_range: tuple[float, float] | None = None,
    approach_range: tuple[float, float] | None = None,
) -> list[dict[str, Any]]:
    """Simulate the benchmark into ``out_dir`` and write its manifest; return the manifest rows.

    Parameters
    ----------
    out_dir : path
        Created if needed. An existing ``manifest.jsonl`` there is removed first (it would no longer
        describe the folder while the build runs).
    seed : int
        Everything (objects, motion, sensor pattern, noise) follows from it: same seed, same events.
    classes : sequence of str, optional
        A subset of :data:`~dvsgrasp.simulate.CLASSES` (default: all 20, Table I order).
    instances : int
        Instances per class (the paper had 2–4).
    rotation_step : float
        Wrist rotation step in degrees over −90…90.
    workers : int, optional
        Processes to use (default: the CPU count); 1 runs in this process.
    scheduler : str
        ``"processes"`` (a local pool), ``"dask"`` (a local Dask cluster) or ``"tcp://HOST:PORT"`` (a Dask
        scheduler whose workers see ``out_dir``): :func:`dvsgrasp.executor.map_tasks`. The files are the same.
    min_windows : int
        Each recording holds at least this many full 2000-event windows.
    contact_sheet : path, optional
        Also save a PNG with one event frame of every class × instance × pose (rotation nearest 0°).
    sensor, motion : optional
        Sensor and motion parameters (defaults: :class:`SensorConfig`, :class:`MotionConfig`).
    progress : bool
        Show a tqdm progress bar on stderr.
    scene : {"clean", "cluttered", "mixed", "held"}
        ``"clean"``: the object alone on white (the paper's view; the default, unchanged by this option).
        ``"cluttered"``: every recording a scene (:mod:`dvsgrasp.simulate._clutter`: other objects, the table's
        edge and texture, a hand, the distance); ``"mixed"``: each recording one or the other, half and half;
        ``"held"``: every recording a scene with :data:`~dvsgrasp.simulate.HELD` (a hand holds the target, nothing
        else in view; the same drawing as ``"cluttered"`` with that ``clutter``, its rows say ``"held"``). A scene's manifest row gains ``scene``: what it holds, and per window ``target_share`` and ``target_box``.
    clutter : ClutterConfig, optional
        How cluttered the scenes are (default :class:`ClutterConfig`; for ``"held"``, :data:`HELD`).
    tilt_deg : float
        0 (the default): every object lies in a plane facing the sensor, as in the paper. Otherwise each
        recording's object (or scene) is turned out of that plane by an angle drawn uniformly in ±``tilt_deg``
        about a line at a random angle (:func:`~dvsgrasp.simulate.tilt_texture`): it is foreshortened, and the
        manifest's ``axis_deg`` is the image of its axis; the row gains ``tilt`` (``tilt_deg``, ``tilt_axis_deg``).
    solid : bool
        With ``tilt_deg``: draw each object as a solid seen through a pinhole (:func:`~dvsgrasp.simulate.solid_texture`:
        the near side larger, the flat classes' side walls in view, the revolved classes as solids of revolution) instead
        of a flat drawing turned
        orthographically; the same tilt draws. ``tilt`` then also records ``solid``, ``thickness_px`` and
        ``focal_px``. Clean scenes only.
    size_range : (float, float), optional
        Vary the viewing distance: each recording's apparent size is the default's times a factor drawn
        log-uniformly in ``[lo, hi]`` (e.g. ``(0.5, 2.0)``: from twice to half the distance), so a large object
        reaches past the border as a near one does. The row gains ``size`` (the factor). Default: none (the
        paper's nearly fixed distance, ``MotionConfig.scale_range``). Clean scenes only.
    speed_range : (float, float), optional
        Vary the hand's speed: each recording's sway speed (``MotionConfig.speed_px_s``, 140 px/s r.m.s.) times a
        factor drawn log-uniformly in ``[lo, hi]``. Slow hands make long windows whose edges pass a pixel rarely,
        so many signal events lack a recent neighbour and the noise weighs more: ``(0.05, 0.3)`` gives windows of
        161 ms (median; 64–351 ms, 10th–90th percentile) like the real BioLab DVS128 recordings (docs/realism.md). The tremor and the wrist's wobble
        are unchanged. The row gains ``speed`` (the factor). Default: none (140 px/s, a hand in motion). Any
        scene.
    approach_range : (float, float), optional
        A real reach in every recording: its time to contact (:attr:`MotionConfig.time_to_contact_s`, seconds)
        drawn log-uniformly in ``[lo, hi]``, so the image looms, ``s0 / (1 − t/τ)``, until it has grown
        :data:`~dvsgrasp.simulate.MAX_APPROACH_GROWTH` times (a reach from 40 cm to 10 cm) or the recording has its
        events; the object may leave the view as it grows. The row gains ``time_to_contact_s``; a window's
        apparent growth is ``1 / (1 − t/τ)`` at its time t from the recording's start. Default: none (the slow
        linear drift of ``approach_per_s``). With a ``scene`` the whole scene looms.

    Raises
    ------
    ValueError
        Unknown class, ``instances`` < 1, a bad rotation step.
    """
    sensor = sensor or SensorConfig()
    motion = motion or MotionConfig()
    classes, size_range, speed_range, approach_range, rots = check_options(
        classes, instances, rotation_step, min_windows, scene, tilt_deg, solid, size_range, speed_range, approach_range)
    clutter = clutter or (HELD if scene == "held" else ClutterConfig())
    preview_rot = min(rots, key=abs)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    manifest = out / MANIFEST
    if manifest.exists():
        manifest.unlink()

    min_events = min_windows * WINDOW_EVENTS
    tasks = [
        (str(out), c, i, pose, rots, int(seed), sensor, motion, min_events, preview_rot, scene, clutter, float(tilt_deg), bool(solid),
         size_range, speed_range, approach_range)
        for c in classes for i in range(instances) for pose in POSES
    ]  # fmt: skip
    workers = max(1, min(workers or os.cpu_count() or 1, len(tasks)))
    t0 = time.perf_counter()
    results: list[tuple[list[dict[str, Any]], np.ndarray | None]] = []
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(tasks) * len(rots), unit="rec", desc="synth", dynamic_ncols=True)
    try:
        for res in map_tasks(_task, tasks, scheduler, workers):  # one task per class × instance × pose
            results.append(res)
            if bar is not None:
                bar.update(len(rots))
    finally:
        if bar is not None:
            bar.close()
    elapsed = time.perf_counter() - t0

    rows = [row for rs, _ in results for row in rs]
    short = [r["file"] for r in rows if r["n_events"] < min_events]
    if short:
        why = ("the reach ended once the image had grown fourfold" if approach_range is not None
               else "the object moved too little in the longest recording time")
        warnings.warn(f"{len(short)} recordings hold fewer than {min_windows} full windows of {WINDOW_EVENTS} events "
                      f"({why}), e.g. {short[0]}", stacklevel=2)
    if contact_sheet is not None:
        labels = [(t[1], t[2], t[3]) for t in tasks]
        save_contact_sheet(contact_sheet, labels, [p for _, p in results], preview_rot)
    info = {
        "generator": f"dvsgrasp {__version__} (dvsgrasp.simulate)",
        "seed": int(seed),
        "classes": classes,
        "instances": int(instances),
        "poses": list(POSES),
        "rotation_step_deg": float(rotation_step),
        "rotations_deg": rots,
        "min_windows": int(min_windows),
        "window_events": WINDOW_EVENTS,
        "n_recordings": len(rows),
        "n_events": int(sum(r["n_events"] for r in rows)),
        "build_seconds": round(elapsed, 2),
        "workers": workers,
        "sensor": asdict(sensor),
        "motion": asdict(motion),
        **({"scene": scene, "clutter": asdict(clutter)} if scene != "clean" else {}),
        **({"tilt_deg": float(tilt_deg)} if tilt_deg else {}),
        **({"solid": True, "focal_px": DEFAULT_FOCAL_PX} if solid else {}),
        **({"size_range": list(size_range)} if size_range is not None else {}),
        **({"speed_range": list(speed_range)} if speed_range is not None else {}),
        **({"approach_range": list(approach_range)} if approach_range is not None else {}),
    }
    with open(out / "benchmark.json", "w") as f:
        json.dump(info, f, indent=2)
    tmp = out / (MANIFEST + ".tmp")
    with open(tmp, "w") as f:
        for row in rows:
            f.write(json.dumps(row) + "\n")
    os.replace(tmp, manifest)
    return rows


#: The fields every manifest row must have; ``grasps`` and ``split`` are derived from Table I when absent.
MANIFEST_FIELDS = ("file", "class", "instance", "pose", "axis_deg")


def read_manifest(path: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """The rows of a benchmark's ``manifest.jsonl`` (give the file or its folder), checked against Table I.

    Every row must name its ``file``, ``class`` (a Table I class), ``instance``, ``pose`` (front or back) and
    ``axis_deg``. Its ``grasps`` (the class's Table I set, in :data:`~dvsgrasp.taxonomy.GRASPS` order) and ``split``
    (``"unseen"`` for the paper's five unseen classes, else ``"seen"``) are filled in when absent and must agree
    with Table I when present, so that a manifest written by hand or by another version cannot disagree with it.

    Raises
    ------
    FileNotFoundError
        No manifest: the benchmark was not built there, or its build has not finished (it is written last).
    CorruptDataError
        A line is not JSON, lacks a field, names a class not in Table I or a pose not front/back, or states
        grasps or a split that disagree with Table I; or the manifest lists no recording.
    """
    from ..errors import CorruptDataError
    from ..taxonomy import GRASPS, TABLE_I, UNSEEN_CLASSES

    p = Path(path)
    if p.is_dir():
        p = p / MANIFEST
    rows = []
    with open(p) as f:
        for i, line in enumerate(f, 1):
            if not line.strip():
                continue
            try:
                row = json.loads(line)
            except json.JSONDecodeError as exc:
                raise CorruptDataError(f"{p}: line {i} is not JSON ({exc.msg})") from None
            missing = [k for k in MANIFEST_FIELDS if k not in row]
            if missing:
                raise CorruptDataError(f"{p}: line {i} lacks {', '.join(missing)}")
            cls = row["class"]
            if cls not in TABLE_I:
                raise CorruptDataError(f"{p}: line {i}: class {cls!r} is not in Table I")
            if row["pose"] not in POSES:
                raise CorruptDataError(f"{p}: line {i}: pose {row['pose']!r} is not one of {POSES}")
            grasps = [g for g in GRASPS if g in TABLE_I[cls]]
            if "grasps" in row and frozenset(row["grasps"]) != TABLE_I[cls]:
                raise CorruptDataError(f"{p}: line {i}: grasps {row['grasps']} disagree with Table I for {cls!r}")
            split = "unseen" if cls in UNSEEN_CLASSES else "seen"
            if "split" in row and row["split"] != split:
                raise CorruptDataError(f"{p}: line {i}: split {row['split']!r} disagrees with the paper's for {cls!r}")
            rows.append({**row, "grasps": row.get("grasps", grasps), "split": split})
    if not rows:
        raise CorruptDataError(f"{p}: no recordings listed")
    return rows


def save_contact_sheet(
    path: str | os.PathLike[str],
    labels: Iterable[tuple[str, int, str]],
    frames: Iterable[np.ndarray | None],
    rotation_deg: float = 0.0,
) -> None:
    """Save one PNG of event frames (ON red, OFF blue), one tile per (class, instance, pose).

    Rows are classes, columns instance × pose; each tile is the recording's second 2000-event window.
    """
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    labels = list(labels)
    frames = list(frames)
    classes = list(dict.fromkeys(c for c, _, _ in labels))
    cols = list(dict.fromkeys((i, p) for _, i, p in labels))
    tile = {(c, i, p): f for (c, i, p), f in zip(labels, frames)}
    fig = Figure(figsize=(1.25 * len(cols) + 1.4, 1.25 * len(classes) + 0.9))
    axes = fig.subplots(len(classes), len(cols), squeeze=False)
    for r, c in enumerate(classes):
        for k, (i, p) in enumerate(cols):
            ax = axes[r][k]
            f = tile.get((c, i, p))
            if f is not None:
                ax.imshow(f, origin="lower", interpolation="nearest")
            ax.set_xticks([])
            ax.set_yticks([])
            if r == 0:
                ax.set_title(f"instance {i}\n{p}", fontsize=8)
            if k == 0:
                ax.set_ylabel(c.replace("_", " "), fontsize=8, rotation=0, ha="right", va="center")
    fig.suptitle(f"Simulated DVS128 benchmark\none 2000-event window per class, instance, pose (wrist at {rotation_deg:g}°)",
                 fontsize=9)
    fig.legend(handles=[Patch(color="red", label="ON"), Patch(color="blue", label="OFF")], loc="lower center",
               fontsize=8, ncol=2, frameon=False)
    top = 1 - 0.8 / fig.get_figheight()
    fig.tight_layout(rect=(0, 0.25 / fig.get_figheight(), 1, top))
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=72)
