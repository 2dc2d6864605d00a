"""Where a config's streams come from: simulated seeds, or recorded files, as Parquet paths.

For ``[streams] seeds`` the sessions are simulated once into the streams folder
(:func:`bento_gym.recording.simulate_streams`). For ``[streams] files`` nothing is simulated:
a Parquet file is used as it is; a CSV log is imported with ``[streams.csv]``'s options
(:func:`bento_gym.importing.import_log`) into ``imported_{stem}_{key}.parquet`` in the streams
folder, ``key`` naming the log's SHA-256 and the options (so a changed log or option is
imported again, an unchanged one reused). Every file is checked before any run: the observed
signals and the cumulant must be there (an error names the file and the signal), and a signal
mostly outside its physical bounds gets a warning naming its likely unit.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from bento_gym.checksums import file_sha256
from bento_gym.experiment.config import ExperimentConfig
from bento_gym.importing import import_log
from bento_gym.recording import simulate_streams
from bento_gym.streams import read_stream, read_stream_metadata, write_stream
from bento_gym.units import warn_out_of_bounds

__all__ = ["file_records", "needed_signals", "resolve_streams"]


def needed_signals(config: ExperimentConfig) -> tuple[str, ...]:
    """The signals the config's runs read: every swept subset's, and the cumulant."""
    names = [s for signals in config.sensors.sets().values() for s in signals]
    return tuple(dict.fromkeys([*names, config.gvf.cumulant]))


def file_records(config: ExperimentConfig) -> list[dict[str, str]]:
    """``{"name", "sha256"}`` of each of ``[streams] files``, in order (empty for seeds)."""
    return [{"name": Path(f).name, "sha256": file_sha256(f)} for f in config.streams.files]


def _is_parquet(path: Path) -> bool:
    with open(path, "rb") as file:
        return file.read(4) == b"PAR1"


def _imported(path: Path, sha256: str, config: ExperimentConfig, folder: Path) -> Path:
    options = config.streams.csv
    key = hashlib.sha256(f"{sha256} {options!r}".encode()).hexdigest()[:16]
    target = folder / f"imported_{path.stem}_{key}.parquet"
    if target.exists():
        if read_stream_metadata(target).get("source_sha256") != sha256:
            raise ValueError(f"{target}: not an import of {path.name}, so it is not overwritten")
        return target
    return write_stream(import_log(path, options), target)


def resolve_streams(
    config: ExperimentConfig, folder: Path, records: list[dict[str, str]], jobs: int
) -> dict[int, Path]:
    """Each stream of the grid (a seed, or a file's index) -> its Parquet file.

    Args:
        config: A validated config.
        folder: The streams folder (simulated and imported streams).
        records: :func:`file_records` of the config.
        jobs: Worker processes for simulation.

    Raises:
        ValueError: A file lacks a needed signal or is not a readable stream (naming it), or a
            foreign file is where a stream would be written.
    """
    if not config.streams.files:
        seeds = list(config.streams.seeds)
        paths = simulate_streams(seeds, config.streams.trials, folder, jobs=jobs)
        return dict(zip(seeds, paths, strict=True))
    needed = needed_signals(config)
    streams = {}
    for index, (file, record) in enumerate(zip(config.streams.files, records, strict=True)):
        path = Path(file)
        try:
            stream = (
                path if _is_parquet(path) else _imported(path, record["sha256"], config, folder)
            )
            df = read_stream(stream, needed)
        except ValueError as exc:
            raise ValueError(f"[streams].files: {path.name}: {exc}") from None
        warn_out_of_bounds(df, needed, path.name)
        streams[index] = stream
    return streams
