"""Run a config's grid on local cores or on a Dask cluster, resumably.

Layout of a results directory ``DIR``:

* ``DIR/experiment.json``: the fields that change a run's numbers but not its id (trials,
  the GVF, the run options) and the model and package versions; resuming with different
  settings is refused (see :mod:`~bento_gym.experiment.identity`). Its ``provenance`` object
  (not compared on a resume) records the last invocation: versions, commit, model, machine,
  the full resolved config, start and end times
  (:func:`~bento_gym.provenance.experiment_provenance`).
* ``DIR/.lock``: held (``flock``) by the sweep writing ``DIR``; a second one is refused.
* ``DIR/streams/``: the simulated streams, one Parquet file per seed (cached), or the CSV logs
  of ``[streams] files`` imported (see :mod:`bento_gym.experiment.sources`); for files,
  ``experiment.json`` lists each one's name and SHA-256, and each row has ``stream_file``
  and ``stream_sha256``.
* ``DIR/runs/<run_id>.parquet``: one results row per finished run, written atomically and
  durably (:func:`bento_gym.files.atomic_path`) the moment the run finishes, with its spec's
  ``fingerprint``; its prediction trace is in ``DIR/traces/<run_id>.parquet`` (and its whole
  log in ``DIR/logs/`` if asked), written before the row, so a row that reads back with its
  fingerprint means a complete run. A run that raises, or whose worker dies 3 times, gets a
  row with ``failed`` true and its ``error``, and the sweep goes on.
* ``DIR/results.parquet``: all rows of the grid, in grid order, assembled at the end.

A sweep killed at any point is resumed by running the same command again: runs whose row
reads back with a matching fingerprint are skipped, the others (failed ones too) are run.
Local workers die with the driver, even on SIGKILL (:mod:`bento_gym.workers`). Ctrl-C or
SIGTERM (a batch scheduler's stop) ends a local sweep cleanly: queued runs are cancelled and
the workers shut down.

Both backends call the same :func:`~bento_gym.experiment.tasks.run_task`; results are written
by the driver process, so a remote cluster needs no shared file system (streams are sent to
the workers once).
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import sys
import threading
import uuid
import warnings
from collections.abc import Callable, Iterable, Iterator
from dataclasses import asdict
from pathlib import Path
from typing import Any

import pandas as pd
from tqdm import tqdm

from bento_gym.arm import CONTROL_HZ
from bento_gym.checksums import file_sha256
from bento_gym.construction import build_streams
from bento_gym.dataset import load_dataset
from bento_gym.experiment.budget import check_memory
from bento_gym.experiment.checks import as_tuple
from bento_gym.experiment.coders import param_columns
from bento_gym.experiment.config import ExperimentConfig
from bento_gym.experiment.grid import Spec, expand, grid_size
from bento_gym.experiment.identity import (
    check_experiment,
    dataset_record,
    fingerprint,
    row_is_done,
)
from bento_gym.experiment.sources import file_records, resolve_streams
from bento_gym.experiment.tasks import run_task
from bento_gym.experiment.warmup import (
    COMPILING_MESSAGE,
    cold_units,
    collector_paused,
    compile_unit,
    units_of,
)
from bento_gym.files import atomic_path, clean_stale_temps, exclusive_dir, write_parquet_atomic
from bento_gym.jit import load_registries
from bento_gym.provenance import experiment_provenance, utc_now
from bento_gym.streams import read_stream, read_stream_metadata
from bento_gym.workers import Background, run_pool

__all__ = ["BACKENDS", "read_results", "run_experiment"]

BACKENDS: tuple[str, ...] = ("local", "dask")
RETRIES = 2
"""Further attempts of a run whose local worker died (then it is recorded as failed)."""


def _row_frame(rows: list[dict[str, Any]]) -> pd.DataFrame:
    """A run's results rows with fixed dtypes (nullable ints for fields a coder does not have)."""
    frame = pd.DataFrame(rows)
    dtypes = {int: "Int64", float: "float64", str: "string"}
    for col, kind in param_columns().items():
        if col != "seed":
            frame[col] = frame[col].astype(dtypes[kind])
    frame["diverged_at"] = frame["diverged_at"].astype("Int64")
    return frame


def _failed(spec: Spec, error: str) -> dict[str, Any]:
    """The result of a run that did not finish: its fields, ``failed`` and the ``error``."""
    row = spec.fields() | {"diverged": False, "diverged_at": None}
    return {"row": row | {"failed": True, "error": error}, "trace": None, "log": None, "spec": spec}


def _attempt(spec: Spec, stream: Any) -> dict[str, Any]:
    """:func:`run_task`, with an exception turned into a failed result (the sweep goes on)."""
    try:
        result = run_task(spec, stream)
    except Exception as exc:  # recorded in the row, not lost
        return _failed(spec, f"{type(exc).__name__}: {exc}".splitlines()[0])
    for row in _rows(result):
        row |= {"failed": False, "error": ""}
    return result | {"spec": spec}


def _rows(result: dict[str, Any]) -> list[dict[str, Any]]:
    """A result's rows: one, or a Horde's one per GVF."""
    return result["rows"] if "rows" in result else [result["row"]]


def _save_run(out: Path, result: dict[str, Any], hashes: dict[tuple[str, int], str]) -> None:
    rows = _rows(result)
    run_id = rows[0]["run_id"]
    if result["trace"] is not None:
        write_parquet_atomic(result["trace"], out / "traces" / f"{run_id}.parquet")
    if result["log"] is not None:
        write_parquet_atomic(result["log"], out / "logs" / f"{run_id}.parquet")
    spec = result["spec"]
    stamp = {"fingerprint": fingerprint(spec, hashes[spec.stream_key])}
    write_parquet_atomic(
        _row_frame([row | stamp for row in rows]), out / "runs" / f"{run_id}.parquet"
    )


def _stream_hash(path: Path) -> str:
    """The content hash a stream file was written with, else the hash of its bytes."""
    return read_stream_metadata(path).get("sha256") or file_sha256(path)


def _write_provenance(out: Path, config: ExperimentConfig, **session: Any) -> None:
    """Set ``experiment.json``'s ``provenance`` (``session``: its times and resume count)."""
    path = out / "experiment.json"
    data = json.loads(path.read_text())
    resolved = json.loads(json.dumps(asdict(config), default=str))
    data["provenance"] = experiment_provenance(resolved, **session)
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(data, indent=2) + "\n")


def _check_streams(config: ExperimentConfig, streams: dict[tuple[str, int], Path]) -> None:
    """Refuse streams too short to score or to calibrate on.

    Every stream must hold complete returns (see :mod:`agents.returns`) and, where
    calibration bounds are used, be longer than the calibration window.
    """
    import pyarrow.parquet as pq

    from agents import complete_returns

    calibrate = "calibration" in as_tuple(config.sensors.bounds)
    gamma = max([g.gamma for g in config.gvfs] or [config.gvf.gamma])
    for (construction, stream), path in streams.items():
        n = pq.read_metadata(path).num_rows
        if config.streams.files:
            where = f"[streams].files: {Path(config.streams.files[stream]).name} has {n} steps"
            advice = "use a longer log"
        else:
            where = f"[streams].trials: {config.streams.trials} trials give {n} steps"
            where += f" (stream {stream})"
            advice = "use more trials"
        if not complete_returns(gamma, n).any():
            raise ValueError(
                f"{where}, too few for any complete return at gamma {gamma:g}; {advice}"
            )
        seconds = config.sensors.calibration_seconds
        if calibrate and n / CONTROL_HZ <= seconds:
            raise ValueError(
                f"[sensors].calibration_seconds: {seconds:g} s is not shorter than stream "
                f"{stream} ({construction}, {n / CONTROL_HZ:.1f} s); use fewer seconds or a "
                "longer stream"
            )


class _Progress:
    """A sweep's progress bar, shown from the first finished run with nothing left compiling.

    Its rate and ETA then measure runs, not the first run's compilation.
    """

    def __init__(self, name: str, total: int, done: int, enabled: bool) -> None:
        self._options = {
            "total": total,
            "desc": name,
            "unit": "run",
            "disable": not enabled,
            "file": sys.stderr,
            "dynamic_ncols": True,
        }
        self._done = done
        self._bar: tqdm | None = None

    def update(self, *, compiling: bool) -> None:
        """Count one finished run."""
        self._done += 1
        if self._bar is not None:
            self._bar.update()
        elif not compiling:
            self._bar = tqdm(initial=self._done, **self._options)

    def close(self) -> None:
        """Close the bar (shown now if it never was)."""
        if self._bar is None:
            self._bar = tqdm(initial=self._done, **self._options)
        self._bar.close()


def _build_streams(
    config: ExperimentConfig, directory: Path, jobs: int, records: list[dict[str, str]]
) -> dict[tuple[str, int], Path]:
    """The stream file of every (construction, seed) of the config, simulated once, cached.

    For ``[streams] files``: each file (imported if it is a CSV log), keyed by its index.
    """
    if config.streams.files:
        resolved = resolve_streams(config, directory, records, jobs)
        return {("sessions", index): Path(path) for index, path in resolved.items()}
    seeds = list(config.streams.seeds)
    sessions = None
    if config.streams.dataset:
        sessions = {s.seed: s.path for s in load_dataset(config.streams.dataset).streams}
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
            sessions=sessions,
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
    pending: list[Spec],
    streams: dict[tuple[str, int], Path],
    jobs: int,
    on_done: Callable[[dict[str, Any]], None],
    ready: Callable[[Spec], bool] | None = None,
) -> None:
    if jobs == 1:
        for spec in pending:
            on_done(_attempt(spec, streams[spec.stream_key]))
        return
    run_pool(
        _attempt,
        [(spec, streams[spec.stream_key]) for spec in pending],
        jobs,
        lambda i, result: on_done(result),
        lambda i, error: on_done(_failed(pending[i], error)),
        retries=RETRIES,
        ready=None if ready is None else lambda i: ready(pending[i]),
    )


def _run_dask(
    pending: list[Spec],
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
        signals = sorted({s for spec in pending if hasattr(spec, "signals") for s in spec.signals})
        signals = sorted({*signals, *(spec.gvf.cumulant for spec in pending)})
        data = {
            key: client.scatter(read_stream(streams[key], signals), broadcast=True)
            for key in needed
        }
        # Unique keys: another sweep on the same cluster may have runs with the same ids.
        session = uuid.uuid4().hex[:12]
        futures = [
            client.submit(_attempt, spec, data[spec.stream_key], key=f"{spec.run_id}-{session}")
            for spec in pending
        ]
        try:
            for future in as_completed(futures):
                on_done(future.result())
                future.release()
        except BaseException:
            client.cancel(futures)
            raise


def _check_scheduler(scheduler: str, timeout: float = 3.0) -> None:
    """Connect to the Dask scheduler once, before any stream is simulated."""
    try:
        from distributed import Client
    except ImportError:
        raise ValueError(
            "--backend dask needs the cluster extra: pip install 'bento-gym[cluster]'"
        ) from None
    try:
        with Client(scheduler, timeout=timeout):
            pass
    except (OSError, ValueError) as exc:
        message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ValueError(f"--scheduler {scheduler}: cannot connect: {message}") from None


def read_results(out: str | Path, specs: Iterable[Spec] | None = None) -> pd.DataFrame:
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
    memory_gib: float | None = None,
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
        streams_dir: Where simulated (and imported) streams are cached (default
            ``out/streams``); a file there that the simulator did not write is never replaced.
        memory_gib: Most memory one run may need (default: half the machine's RAM); runs
            estimated above it are refused before anything runs.

    Returns:
        ``out/results.parquet``'s contents: one row per run of the grid, in grid order.

    Raises:
        ValueError: Bad ``jobs``, ``backend`` or ``scheduler``, a run needs more than
            ``memory_gib``, ``out`` is in use by another sweep, or ``out`` holds runs of a
            config with different learner settings (or rows without ``experiment.json``).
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
    if progress:
        print(f"grid: {grid_size(config)} runs", file=sys.stderr)
    specs = expand(config)
    check_memory(specs, memory_gib)
    if backend == "dask":
        _check_scheduler(scheduler)
    with exclusive_dir(out):
        for folder in (out, out / "runs", out / "traces", out / "logs", out / "streams"):
            clean_stale_temps(folder)
        check_experiment(out, config)
        return _sweep(config, out, specs, jobs, backend, scheduler, progress, streams_dir)


def _sweep(
    config: ExperimentConfig,
    out: Path,
    specs: list[Spec],
    jobs: int,
    backend: str,
    scheduler: str | None,
    progress: bool,
    streams_dir: str | Path | None,
) -> pd.DataFrame:
    started = utc_now()
    records = file_records(config)
    dataset = dataset_record(config)
    if progress:
        seeds, files = config.streams.seeds, config.streams.files
        what = f"{len(seeds)} x {config.streams.trials} trials (simulated once, cached)"
        print(f"streams: {f'{len(files)} file(s)' if files else what}", file=sys.stderr)
    # On a cold kernel cache each unit of kernels compiles (see warmup): locally in a process
    # of its own while the streams are built; on a cluster (whose caches are its own) in the
    # first runs there.
    load_registries()  # before anything forks (workers inherit them)
    cold = cold_units(specs)
    if cold and progress:
        print(COMPILING_MESSAGE, file=sys.stderr)
    # unit -> its background task, or None where the first real run with it compiles it
    in_background = backend == "local" and jobs > 1
    compiling = {unit: i if in_background else None for i, unit in enumerate(cold)}
    background = Background(compile_unit, list(cold.items()) if in_background else [])
    with background:
        with collector_paused() if cold else contextlib.nullcontext():
            streams = _build_streams(config, Path(streams_dir or out / "streams"), jobs, records)
        _check_streams(config, streams)
        hashes = {key: _stream_hash(path) for key, path in streams.items()}

        def finished(spec: Spec) -> bool:
            path = out / "runs" / f"{spec.run_id}.parquet"
            return path.exists() and row_is_done(path, fingerprint(spec, hashes[spec.stream_key]))

        pending = [s for s in specs if not finished(s)]
        pending.sort(key=lambda s: -s.cost)
        done = len(specs) - len(pending)
        if progress and done:
            print(f"resuming: {done} of {len(specs)} runs already done in {out}", file=sys.stderr)
        session = {"runs_already_done": done, "dataset_version": dataset.get("dataset_version")}
        _write_provenance(out, config, started=started, finished=None, **session)

        def save(result: dict[str, Any]) -> None:
            rows = _rows(result)
            if rows[0].get("degenerate"):
                warnings.warn(f"{rows[0]['run_id']}: {rows[0]['degenerate']}", stacklevel=2)
            for row in rows:
                if records:
                    row["stream_sha256"] = records[row["stream"]]["sha256"]
                row |= dataset
            _save_run(out, result, hashes)

        bar = _Progress(config.experiment.name, len(specs), done, progress)

        def still_compiling(unit: Any, finished: bool = False) -> bool:
            """Whether ``unit`` still compiles.

            It is forgotten once its background task is done or, with none, once a run with
            it has ``finished``.
            """
            if unit in compiling:
                task = compiling[unit]
                if finished if task is None else background.done(task):
                    del compiling[unit]
            return unit in compiling

        def ready(spec: Spec) -> bool:
            """No run starts while a unit of it compiles (it would compile it again, elsewhere)."""
            return not any(still_compiling(unit) for unit in units_of(spec))

        def on_done(result: dict[str, Any]) -> None:
            save(result)
            for unit in units_of(result["spec"]):
                still_compiling(unit, finished=True)
            for unit in list(compiling):
                still_compiling(unit)
            bar.update(compiling=bool(compiling))

        # Without background compilation, a run that compiles each cold unit goes first.
        compilers = {id(s) for s in cold.values()} if not in_background else set()
        firsts = [s for s in pending if id(s) in compilers]
        rest = [s for s in pending if id(s) not in compilers]
        with _sigterm_as_interrupt(), contextlib.closing(bar):
            if backend == "dask":  # the first runs compile before the rest start
                _run_dask(firsts, streams, scheduler, on_done)
                _run_dask(rest, streams, scheduler, on_done)
            else:
                _run_local(firsts + rest, streams, jobs, on_done, ready=ready if cold else None)
        _write_provenance(out, config, started=started, finished=utc_now(), **session)
        results = read_results(out, specs)
        write_parquet_atomic(results, out / "results.parquet")
        return results
