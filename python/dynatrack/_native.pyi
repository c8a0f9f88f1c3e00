"""Type stubs of the Rust extension (crates/python): what the package's functions call.
Poses are float64 (N, 31) arrays, markers (N, 15, 3) in metres (z up), times in seconds;
structured results are JSON text."""

import numpy as np
import numpy.typing as npt

Frames = tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], list[float], str]

VERSION: str

def dof_names() -> list[str]: ...
def import_motion(path: str, fps: float | None = None, skeleton: str | None = None, up: str | None = None, units: str | None = None, map: str | None = None) -> Frames: ...
def load_motion(path: str) -> Frames: ...
def track_sequence(
    sequence: str,
    prior: str | None = None,
    filter: str | None = None,
    particles: int | None = None,
    train: list[str] = ...,
    seed: int | None = None,
    config: str | None = None,
    settings: str | None = None,
    out: str | None = None,
    threads: int | None = None,
    estimate: str | None = None,
    figure: str | None = None,
    views: list[str] = ...,
    init: str | None = None,
) -> Frames: ...
def evaluate(track: str, truth: str | None = None, keypoints: str | None = None, scene: str | None = None) -> str: ...
def bench_methods(methods: str, seeds: int, particles: int | None = None) -> list[str]: ...
def bench_all(sequences: list[str], train: list[str], methods: str, seeds: int, particles: int | None = None) -> str: ...
def bench_one(sequence: str, train: list[str], method: str, seed: int, particles: int | None = None, threads: int | None = None) -> str: ...
def bench_aggregate(runs: str) -> str: ...
def bench_check_out(out: str, inputs: list[str]) -> None: ...
def bench_write(out: str, sequences: list[str], train: list[str], methods: str, seeds: int, report: str) -> None: ...
