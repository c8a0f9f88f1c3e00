"""Batch runs: the benchmark and many tracks, in this process or on a Dask cluster.

With a ``dask.distributed.Client`` (a ``LocalCluster`` on one machine; Slurm, PBS, SGE or LSF
through ``dask-jobqueue``, with the same code), every run is one task, run by the Rust tracker in
its worker on ``threads_per_task`` threads; the results are gathered as the tasks finish, with a
count of finished tasks on stderr and the dashboard's address. A task that fails (an error, or
its worker dying more often than the scheduler's ``allowed-failures``) is reported in the result,
and the others' results are kept. The numbers do not depend on where a run ran: every run is
seeded by its seed alone, and the aggregate is summed in the benchmark's order.
"""

from __future__ import annotations

import json
import os
import sys
from dataclasses import dataclass
from typing import Any, Callable, Iterable

from . import Track, _native, track
from ._errors import DynatrackError

PathLike = Any


@dataclass
class TaskFailure:
    """A task of a batch that gave no result: what it was (``task``: its arguments) and why
    (``error``, one line)."""

    task: dict[str, Any]
    error: str


def _one_line(error: BaseException) -> str:
    text = " ".join(str(error).split())
    return text if isinstance(error, DynatrackError) else f"{type(error).__name__}: {text}"


def _gather(client: Any, submit: Callable[[dict[str, Any]], Any], tasks: list[dict[str, Any]], progress: bool, what: str) -> tuple[dict[int, Any], list[TaskFailure]]:
    """Submits every task (``submit(task)`` returns its future), and gathers the results as they
    come: by task index, and the failures in the order of the tasks."""
    from distributed import as_completed

    futures = {submit(task): i for i, task in enumerate(tasks)}
    if progress:
        link = getattr(client, "dashboard_link", None)
        print(f"dynatrack {what}: {len(tasks)} tasks submitted" + (f"; dashboard: {link}" if link else ""), file=sys.stderr, flush=True)
    results: dict[int, Any] = {}
    failed: dict[int, TaskFailure] = {}
    for done, future in enumerate(as_completed(futures), start=1):
        i = futures[future]
        try:
            results[i] = future.result()
        except BaseException as error:  # noqa: BLE001 (every failure of a task is reported, not raised)
            if isinstance(error, KeyboardInterrupt):
                raise
            failed[i] = TaskFailure(tasks[i], _one_line(error))
        if progress:
            print(f"dynatrack {what}: {done}/{len(tasks)} tasks finished, {len(failed)} failed", file=sys.stderr, flush=True)
    return results, [failed[i] for i in sorted(failed)]


def _bench_task(sequence: str, train: list[str], method: str, seed: int, particles: int | None, threads: int | None) -> dict[str, Any]:
    """One run of the benchmark in a worker: ``experiments::bench::bench_run``'s record."""
    return json.loads(_native.bench_one(sequence, train, method, seed, particles, threads))


def bench(
    sequences: Iterable[PathLike],
    train: Iterable[PathLike],
    methods: str | Iterable[str] = "physics,pf-smooth,pf-mocap,apf5-smooth,apf5-mocap",
    seeds: int = 3,
    particles: int | None = None,
    client: Any = None,
    threads_per_task: int | None = 1,
    progress: bool = True,
    out: PathLike | None = None,
) -> dict[str, Any]:
    """Every method on every sequence folder over seeds 1..``seeds``, as ``dynatrack bench --json``.

    Returns ``{"methods": {name: {abs_mm, rel_mm, plausibility, truth_plausibility,
    frames_per_s, runs, sequences}}, "failures": [...]}``: ``methods`` as the command prints it
    (the same numbers for the same inputs, but for the measured speed), ``failures`` the runs
    that gave no result (with ``client`` only; the aggregate is of the others).

    ``methods``: names (``physics``, ``pf-<prior>``, ``apf<layers>-<prior>``) as a list or
    comma-separated. ``client``: a ``dask.distributed.Client``; one task per (sequence, method,
    seed), each on ``threads_per_task`` threads (None: one per core). Without a client the runs go
    one after the other in this process (all cores), and the first error is raised. ``out``: write
    the results folder as ``bench --out`` does (checked before the runs).
    """
    names = methods if isinstance(methods, str) else ",".join(methods)
    checked = _native.bench_methods(names, seeds, particles)
    sequences = [os.path.abspath(os.fspath(s)) for s in sequences]
    train = [os.path.abspath(os.fspath(t)) for t in train]
    if out is not None:
        out = os.fspath(out)
        _native.bench_check_out(out, sequences + train)
    if client is None:
        report = json.loads(_native.bench_all(sequences, train, ",".join(checked), seeds, particles))
        result = {"methods": report["methods"], "failures": []}
    else:
        result = _bench_on(client, sequences, train, checked, seeds, particles, threads_per_task, progress)
    if out is not None:
        _native.bench_write(out, sequences, train, ",".join(checked), seeds, json.dumps({"methods": result["methods"]}))
    return result


def _bench_on(client: Any, sequences: list[str], train: list[str], checked: list[str], seeds: int, particles: int | None, threads_per_task: int | None, progress: bool) -> dict[str, Any]:
    """The benchmark's runs as one task each on ``client``, aggregated."""
    # The benchmark's order (method, sequence, seed), which the aggregate sums in.
    tasks = [dict(sequence=s, train=train, method=m, seed=seed, particles=particles, threads=threads_per_task) for m in checked for s in sequences for seed in range(1, seeds + 1)]
    results, failures = _gather(client, lambda t: client.submit(_bench_task, **t, pure=False), tasks, progress, "bench")
    runs = [results[i] for i in sorted(results)]
    report = json.loads(_native.bench_aggregate(json.dumps(runs)))
    return {"methods": report["methods"], "failures": [{"sequence": f.task["sequence"], "method": f.task["method"], "seed": f.task["seed"], "error": f.error} for f in failures]}


def track_many(sequences: Iterable[PathLike], client: Any = None, out: PathLike | None = None, progress: bool = True, threads_per_task: int | None = 1, **options: Any) -> list[Track | TaskFailure]:
    """:func:`dynatrack.track` on every sequence folder with the same ``options`` (prior, filter,
    particles, train, seed, config), in their order: a :class:`Track` for each, or a
    :class:`TaskFailure` for one that failed. ``out``: a folder that gets each track's folder,
    named as its sequence's. ``client``: a ``dask.distributed.Client``, one task per sequence on
    ``threads_per_task`` threads; without one, in this process one after the other (all cores),
    failures reported the same way.
    """
    if "threads" in options:
        raise TypeError("track_many: threads_per_task, not threads")
    sequences = [os.path.abspath(os.fspath(s)) for s in sequences]
    options = dict(options)
    if "train" in options:
        options["train"] = [os.path.abspath(os.fspath(t)) for t in options["train"]]
    if "config" in options and isinstance(options["config"], (str, os.PathLike)):
        options["config"] = os.path.abspath(os.fspath(options["config"]))
    tasks = []
    for s in sequences:
        task = dict(options, sequence=s)
        if out is not None:
            task["out"] = os.path.join(os.path.abspath(os.fspath(out)), os.path.basename(s.rstrip(os.sep)))
        tasks.append(task)
    if client is None:
        outcome: list[Track | TaskFailure] = []
        for done, task in enumerate(tasks, start=1):
            try:
                outcome.append(track(**task))
            except DynatrackError as error:
                outcome.append(TaskFailure(task, _one_line(error)))
            if progress:
                print(f"dynatrack track_many: {done}/{len(tasks)} tracked", file=sys.stderr, flush=True)
        return outcome
    results, failures = _gather(client, lambda t: client.submit(track, **t, threads=threads_per_task, pure=False), tasks, progress, "track_many")
    by_task = {id(f.task): f for f in failures}
    return [results[i] if i in results else by_task[id(tasks[i])] for i in range(len(tasks))]
