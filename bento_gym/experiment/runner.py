"""Run a config's grid on local cores or on a Dask cluster, resumably.

Layout of a results directory ``DIR``:

* ``DIR/experiment.json``: the fields that change a run's numbers but not its id (trials,
  the GVF, the run options); resuming with different ones is refused.
* ``DIR/streams/``: the simulated streams, one Parquet file per seed (cached).
* ``DIR/runs/<run_id>.parquet``: one results row per finished run, written atomically
  (temporary file, then :func:`os.replace`) the moment the run finishes; its prediction trace
  is in ``DIR/traces/<run_id>.parquet`` (and its whole log in ``DIR/logs/`` if asked), written
  before the row, so an existing row means a complete run.
* ``DIR/results.parquet``: all rows of the grid, in grid order, assembled at the end.

A sweep killed at any point is resumed by running the same command again: runs whose row
exists are skipped, the others are run. Ctrl-C or SIGTERM (a batch scheduler's stop) ends a
local sweep cleanly: queued runs are cancelled and the workers shut down.

Both backends call the same :func:`~bento_gym.experiment.tasks.run_task`; results are written
by the driver process, so a remote cluster needs no shared file system (streams are sent to
the workers once).
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import json
import os
import signal
import sys
import threading
import uuid
from collections.abc import Callable, Iterable, Iterator
from dataclasses import asdict
from pathlib import Path
from typing import Any

import pandas as pd
from tqdm import tqdm

from bento_gym.arm import CONTROL_HZ
from bento_gym.construction import build_streams
from bento_gym.experiment.checks import as_tuple
from bento_gym.experiment.coders import param_columns
from bento_gym.experiment.config import ExperimentConfig
from bento_gym.experiment.grid import RunSpec, expand
from bento_gym.experiment.tasks import run_task
from bento_gym.files import atomic_path, write_parquet_atomic
from bento_gym.streams import read_stream

__all__ = ["BACKENDS", "read_results", "run_experiment"]

BACKENDS: tuple[str, ...] = ("local", "dask")


def _row_frame(rows: list[dict[str, Any]]) -> pd.DataFrame:
    """A run's results rows with fixed dtypes (nullable ints for fields a coder does not have)."""
    frame = pd.DataFrame(rows)
    for col, kind in param_columns().items():
        if col != "seed":
            frame[col] = frame[col].astype("Int64" if kind is int else "float64")
    frame["diverged_at"] = frame["diverged_at"].astype("Int64")
    return frame


def _save_run(out: Path, result: dict[str, Any]) -> None:
    rows = result["rows"] if "rows" in result else [result["row"]]  # a Horde: one per GVF
    run_id = rows[0]["run_id"]
    write_parquet_atomic(result["trace"], out / "traces" / f"{run_id}.parquet")
    if result["log"] is not None:
        write_parquet_atomic(result["log"], out / "logs" / f"{run_id}.parquet")
    write_parquet_atomic(_row_frame(rows), out / "runs" / f"{run_id}.parquet")


def _check_fingerprint(out: Path, config: ExperimentConfig) -> None:
    streams = config.streams
    fingerprint = {
        "trials": streams.trials,
        "operator": streams.operator + (f"-{streams.mode}" if streams.operator == "human" else ""),
        "gvf": asdict(config.gvf),
        "run": asdict(config.run),
    }
    fingerprint = json.loads(json.dumps(fingerprint))  # tuples as lists, as read back
    path = out / "experiment.json"
    if path.exists():
        before = json.loads(path.read_text())
        for key, value in fingerprint.items():
            # An out dir from before operators were recorded holds scripted runs.
            if before.get(key, "scripted" if key == "operator" else None) != value:
                raise ValueError(
                    f"--out {out}: was run with a different {key} ({before.get(key)}), "
                    f"so its runs cannot be resumed with {value}; use another --out"
                )
        return
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(fingerprint, indent=2) + "\n")


def _check_streams(config: ExperimentConfig, streams: dict[tuple[str, int], Path]) -> None:
    """Refuse streams too short to score or to calibrate on.

    Every stream must hold complete returns (see :mod:`agents.returns`) and, where
    calibration bounds are used, be longer than the calibration window.
    """
    import pyarrow.parquet as pq

    from agents import complete_returns

    calibrate = "calibration" in as_tuple(config.sensors.bounds)
    gamma = max([g.gamma for g in config.gvfs] or [config.gvf.gamma])
    for (construction, seed), path in streams.items():
        n = pq.read_metadata(path).num_rows
        if not complete_returns(gamma, n).any():
            raise ValueError(
                f"[streams].trials: {config.streams.trials} trials give {n} steps (stream "
                f"{seed}), too few for any complete return at gamma {gamma:g}; "
                "use more trials"
            )
        seconds = config.sensors.calibration_seconds
        if calibrate and n / CONTROL_HZ <= seconds:
            raise ValueError(
                f"[sensors].calibration_seconds: {seconds:g} s is not shorter than stream "
                f"{seed} ({construction}, {n / CONTROL_HZ:.1f} s); use fewer seconds or more trials"
            )


def _build_streams(
    config: ExperimentConfig, directory: Path, jobs: int
) -> dict[tuple[str, int], Path]:
    """The stream file of every (construction, seed) of the config, simulated once, cached."""
    seeds = list(config.streams.seeds)
    streams = {}
    for construction in as_tuple(config.streams.construction):
        paths = build_streams(
            construction,
            seeds,
            config.streams.trials,
            directory,
            session=config.streams.session,
            jobs=jobs,
            operator=config.streams.operator,
            mode=config.streams.mode if config.streams.operator == "human" else None,
        )
        streams |= {(construction, seed): Path(p) for seed, p in zip(seeds, paths, strict=True)}
    return streams


@contextlib.contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    """Let SIGTERM (a batch scheduler's stop) end a sweep as Ctrl-C does, shutting workers down."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(signum: int, frame: object) -> None:
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _run_local(
    pending: list[RunSpec],
    streams: dict[tuple[str, int], Path],
    jobs: int,
    on_done: Callable[[dict[str, Any]], None],
) -> None:
    if jobs == 1:
        for spec in pending:
            on_done(run_task(spec, streams[spec.stream_key]))
        return
    with cf.ProcessPoolExecutor(max_workers=jobs) as pool:
        futures = [pool.submit(run_task, spec, streams[spec.stream_key]) for spec in pending]
        try:
            for future in cf.as_completed(futures):
                on_done(future.result())
        except BaseException:
            pool.shutdown(wait=True, cancel_futures=True)
            raise


def _run_dask(
    pending: list[RunSpec],
    streams: dict[tuple[str, int], Path],
    scheduler: str,
    on_done: Callable[[dict[str, Any]], None],
) -> None:
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise ValueError(
            "--backend dask needs the cluster extra: pip install 'bento-gym[cluster]'"
        ) from None
    with Client(scheduler) as client:
        needed = sorted({spec.stream_key for spec in pending})
        data = {key: client.scatter(read_stream(streams[key]), broadcast=True) for key in needed}
        # Unique keys: another sweep on the same cluster may have runs with the same ids.
        session = uuid.uuid4().hex[:12]
        futures = [
            client.submit(run_task, spec, data[spec.stream_key], key=f"{spec.run_id}-{session}")
            for spec in pending
        ]
        try:
            for future in as_completed(futures):
                on_done(future.result())
                future.release()
        except BaseException:
            client.cancel(futures)
            raise


def read_results(out: str | Path, specs: Iterable[RunSpec] | None = None) -> pd.DataFrame:
    """Rows of finished runs in ``out`` (those of ``specs``, in order; else every row).

    Args:
        out: A results directory.
        specs: Runs to read, e.g. a config's grid; ``None`` for every finished run.

    Returns:
        One row per run.
    """
    runs = Path(out) / "runs"
    if specs is None:
        paths = sorted(runs.glob("*.parquet"))
    else:
        paths = [runs / f"{spec.run_id}.parquet" for spec in specs]
    frames = [pd.read_parquet(p) for p in paths if p.exists()]
    if not frames:
        raise ValueError(f"{out}: no finished runs in {runs}")
    return pd.concat(frames, ignore_index=True)


def run_experiment(
    config: ExperimentConfig,
    out: str | Path,
    *,
    jobs: int | None = None,
    backend: str = "local",
    scheduler: str | None = None,
    progress: bool = True,
    streams_dir: str | Path | None = None,
) -> pd.DataFrame:
    """Run every run of a config not yet finished in ``out``; return all its rows.

    Args:
        config: A validated config.
        out: Results directory (created; reused to resume).
        jobs: Local worker processes (default: the usable cores); also used to simulate
            the streams. 1 runs everything in this process.
        backend: ``"local"`` or ``"dask"``.
        scheduler: Address of a running Dask scheduler (``tcp://HOST:PORT``), for ``"dask"``.
        progress: Show a progress bar with ETA on stderr.
        streams_dir: Where simulated streams are cached (default ``out/streams``).

    Returns:
        ``out/results.parquet``'s contents: one row per run of the grid, in grid order.

    Raises:
        ValueError: Bad ``jobs``, ``backend`` or ``scheduler``, or ``out`` holds runs of a
            config with different learner settings.
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend: expected one of {', '.join(BACKENDS)}, got {backend!r}")
    if (backend == "dask") != (scheduler is not None):
        raise ValueError("--scheduler: required with --backend dask, and only with it")
    if jobs is None:
        jobs = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    if not isinstance(jobs, int) or isinstance(jobs, bool) or jobs < 1:
        raise ValueError(f"jobs: expected an int >= 1, got {jobs!r}")
    out = Path(out)
    _check_fingerprint(out, config)
    specs = expand(config)
    seeds = list(config.streams.seeds)
    if progress:
        print(
            f"streams: {len(seeds)} x {config.streams.trials} trials (simulated once, cached)",
            file=sys.stderr,
        )
    streams = _build_streams(config, Path(streams_dir or out / "streams"), jobs)
    _check_streams(config, streams)
    pending = [s for s in specs if not (out / "runs" / f"{s.run_id}.parquet").exists()]
    pending.sort(key=lambda s: -s.cost)
    bar = tqdm(
        total=len(specs),
        initial=len(specs) - len(pending),
        desc=config.experiment.name,
        unit="run",
        disable=not progress,
        file=sys.stderr,
        dynamic_ncols=True,
    )

    def on_done(result: dict[str, Any]) -> None:
        _save_run(out, result)
        bar.update()

    with bar, _sigterm_as_interrupt():
        if backend == "dask":
            _run_dask(pending, streams, scheduler, on_done)
        else:
            _run_local(pending, streams, jobs, on_done)
    results = read_results(out, specs)
    write_parquet_atomic(results, out / "results.parquet")
    return results
