"""dynatrack: physically plausible 3D human motion from calibrated video.

The tracker of Vondrak, Sigal and Jenkins (a particle filter whose motion prior simulates a
31-DOF body in MuJoCo), in Rust, from Python. Every function calls the library functions the
``dynatrack`` command line calls, with the GIL released, and raises :class:`DynatrackError` with
the command's one-line message. Units: metres, radians, seconds; markers z up.

- :func:`import_motion`, :func:`load_motion`: motion capture fitted to the figure, a :class:`Motion`.
- :func:`track`: a sequence folder tracked, a :class:`Track`; :func:`track_many` over many.
- :func:`evaluate`: a track against ground truth (``dynatrack eval``).
- :func:`bench`: every method on every sequence over seeds (``dynatrack bench --json``), in this
  process or one task per run on a Dask cluster (``client=``).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping, Sequence, Union

import numpy as np

from . import _native
from ._errors import DynatrackError

__all__ = [
    "DOF_NAMES",
    "DynatrackError",
    "Motion",
    "TaskFailure",
    "Track",
    "VERSION",
    "bench",
    "evaluate",
    "import_motion",
    "load_motion",
    "track",
    "track_many",
]

PathLike = Union[str, "os.PathLike[str]"]

#: The version of the Rust library: the crate's and the source's ``git describe``.
VERSION: str = _native.VERSION
#: The names of the figure's 31 pose values, the columns of a pose array (m for the root's
#: translation, rad for every rotation).
DOF_NAMES: list[str] = _native.dof_names()


@dataclass
class Motion:
    """A motion of the figure: poses at a constant frame rate.

    ``frames``: float64 array (N, 31) in :data:`DOF_NAMES` order; ``times``: (N,) s; ``fps``:
    frames per second; ``figure``: the figure's file as a dict (``dimensions``, ``limits``);
    ``summary``: the import's fit (``fit_error_mm`` …), empty for a loaded motion.
    """

    frames: np.ndarray
    times: np.ndarray
    fps: float
    figure: dict[str, Any]
    summary: dict[str, Any] = field(default_factory=dict)
    _markers: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]

    @property
    def dof_names(self) -> list[str]:
        """The names of the pose values, in column order."""
        return list(DOF_NAMES)

    def markers(self) -> np.ndarray:
        """The 15 evaluation markers at every frame, m, z up: float64 array (N, 15, 3)."""
        return self._markers


def _motion(result: tuple, summary: bool) -> Motion:
    frames, markers, times, rest = result
    rest = json.loads(rest)
    fps, figure = rest.pop("fps"), rest.pop("figure")
    return Motion(frames, np.asarray(times, dtype=np.float64), fps, figure, rest if summary else {}, markers)


def import_motion(path: PathLike, fps: float | None = None, **options: Any) -> Motion:
    """Fits the figure to a motion-capture file, as ``dynatrack import`` does.

    ``path``: ``.bvh``, ``.amc`` (its ``.asf`` beside), ``.csv`` joint tracks, ``.c3d`` or a
    DeepMimic ``.txt``. ``fps``: resample the fitted motion to this rate. ``options``: the
    command's other options, ``skeleton`` (path), ``up`` (``"y"`` or ``"z"``), ``units``
    (``"m"``, ``"cm"``, ``"mm"``, ``"in"``, ``"cmu"``), ``map`` (path of a JSON mapping).
    """
    unknown = set(options) - {"skeleton", "up", "units", "map"}
    if unknown:
        raise TypeError(f"import_motion: unknown options {sorted(unknown)} (skeleton, up, units, map)")
    paths = {k: os.fspath(v) for k, v in options.items() if k in ("skeleton", "map") and v is not None}
    result = _native.import_motion(os.fspath(path), fps, paths.get("skeleton"), options.get("up"), options.get("units"), paths.get("map"))
    return _motion(result, summary=True)


def load_motion(path: PathLike) -> Motion:
    """Reads a ``*.motion.json`` (what ``dynatrack import`` and ``track`` write)."""
    return _motion(_native.load_motion(os.fspath(path)), summary=False)


@dataclass
class Track:
    """A tracked sequence: the particles' weighted mean pose at every frame, or that mean
    re-simulated (``track(..., estimate="simulated")``).

    ``frames``: float64 (N, 31); ``times``: (N,) s; ``metrics``: ``abs_mm`` and ``rel_mm``
    (``mean``, ``std`` of the 15-marker errors, mm; None without ground truth);
    ``plausibility`` and ``truth_plausibility`` (the truth's at the same times; None without one):
    ``penetration_mm``, ``float_mm``, ``flight_s``, ``skate_m_per_s`` (held to the truth's
    contacts where there is a truth), ``own_skate_m_per_s`` and ``own_stance_share`` (over the
    motion's own contacts), ``jitter_m_per_s3``;
    ``timing``: seconds per part of the filter; ``jumps``: the side and turn jumps proposed and
    accepted (``proposed``, ``accepted``); ``seconds``, ``frames_per_s``: wall time;
    ``figure``: the tracker's figure; ``config``: the settings it ran with; ``kinetics``: the
    mean re-simulated's loads summarized, as ``track --json``'s; ``reanchors``: with the simulated
    estimate, how often it was put back onto the mean (None for the mean); ``resimulation_s``:
    the re-simulation's time, s; ``out``: the folder written (None when none was asked for).
    """

    frames: np.ndarray
    times: np.ndarray
    metrics: dict[str, Any]
    plausibility: dict[str, float]
    truth_plausibility: dict[str, float] | None
    timing: dict[str, float]
    jumps: dict[str, int]
    seconds: float
    frames_per_s: float
    figure: dict[str, Any]
    config: dict[str, Any]
    kinetics: dict[str, Any]
    resimulation_s: float
    reanchors: int | None = None
    out: str | None = None
    _markers: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]

    def markers(self) -> np.ndarray:
        """The 15 evaluation markers at every frame, m, z up: float64 array (N, 15, 3)."""
        return self._markers


def track(
    sequence: PathLike,
    prior: str | None = "physics",
    filter: str | None = "pf",
    particles: int | None = None,
    train: Iterable[PathLike] = (),
    seed: int | None = 1,
    config: PathLike | Mapping[str, Any] | None = None,
    out: PathLike | None = None,
    threads: int | None = None,
    estimate: str = "mean",
    figure: PathLike | None = None,
    views: Iterable[str] = (),
    init: str | None = None,
) -> Track:
    """Tracks a sequence folder (with ``sequence.json``), as ``dynatrack track`` does.

    ``prior``: ``physics``, ``passive``, ``smooth``, ``constvel`` or ``mocap``; ``filter``:
    ``pf``, ``apf`` (5 layers) or ``apf<layers>``; ``particles`` per layer (default 250 with
    several views, 1000 with one); ``train``: training motions (files or folders) for the mocap
    and physics priors; ``config``: a TOML settings file or a dict of the same keys (nested
    dicts for sections), under ``prior``, ``filter``, ``particles`` and ``seed`` (None: the
    config's); ``out``: write the track's folder (motion, joint CSV, report, overlays) as
    ``track --out``; ``threads``: threads of the filter (None: one per core); ``estimate``:
    ``mean`` or ``simulated`` (the mean re-simulated, ``track --estimate``); ``figure``: the
    tracker's figure file (default: the first training motion's); ``views``: track with these
    camera names only; ``init``: the start pose, ``MOTION.motion.json[:FRAME]`` (default: the
    sequence's ground truth, else its keypoints). Releases the GIL.
    """
    config_path = settings = None
    if isinstance(config, Mapping):
        settings = json.dumps(config)
    elif config is not None:
        config_path = os.fspath(config)
    result = _native.track_sequence(
        os.fspath(sequence),
        prior,
        filter,
        particles,
        [os.fspath(t) for t in train],
        seed,
        config_path,
        settings,
        None if out is None else os.fspath(out),
        threads,
        estimate,
        None if figure is None else os.fspath(figure),
        list(views),
        init,
    )
    frames, markers, times, rest = result
    rest = json.loads(rest)
    return Track(
        frames=frames,
        times=np.asarray(times, dtype=np.float64),
        metrics=rest["metrics"],
        plausibility=rest["plausibility"],
        truth_plausibility=rest["truth_plausibility"],
        timing=rest["timing"],
        jumps=rest["jumps"],
        seconds=rest["seconds"],
        frames_per_s=rest["frames_per_s"],
        figure=rest["figure"],
        config=rest["config"],
        kinetics=rest["kinetics"],
        resimulation_s=rest["resimulation_s"],
        reanchors=rest["reanchors"],
        out=None if out is None else os.fspath(out),
        _markers=markers,
    )


def evaluate(track_or_dir: Track | PathLike, truth: PathLike | None = None, keypoints: PathLike | None = None, scene: str | None = None) -> dict[str, Any]:
    """A track's errors against ground truth and its plausibility, as ``dynatrack eval --json``.

    ``track_or_dir``: a :class:`Track` written with ``out=``, a track folder or a
    ``*.motion.json``; ``truth``: a ``*.motion.json``, a 15-marker joint CSV or a C3D;
    ``keypoints``: a sequence with detected keypoints (reprojection, px); ``scene``: ``flat``,
    ``stairs[:…]``, ``ledge[:…]`` or a scene file (default: the track's recorded scene).
    """
    if isinstance(track_or_dir, Track):
        if track_or_dir.out is None:
            raise DynatrackError("evaluate: the track was not written to a folder: track(..., out=DIR) writes it")
        track_or_dir = track_or_dir.out
    path = lambda p: None if p is None else os.fspath(p)  # noqa: E731
    return json.loads(_native.evaluate(os.fspath(track_or_dir), path(truth), path(keypoints), scene))


from ._batch import TaskFailure, bench, track_many  # noqa: E402 (they use the names above)
