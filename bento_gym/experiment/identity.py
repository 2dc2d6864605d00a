"""What a results directory holds, checked before it is resumed.

* ``DIR/experiment.json`` records the settings that change a run's numbers but not its id
  (trials, the GVF, the run options), the simulator's model version and the package version.
  Resuming with other settings is refused; a directory that holds rows but no
  ``experiment.json`` is refused (its rows' settings are unknown).
* Each results row carries a ``fingerprint``: a SHA-256 of its whole spec, the model version
  and its stream's content hash. On resume a row counts as done only if it reads back and its
  fingerprint matches; anything else (truncated, empty, foreign, older model or stream, a failed
  run) is run again.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict
from pathlib import Path
from typing import Any

from bento_gym.arm import MODEL_VERSION
from bento_gym.experiment.config import ExperimentConfig
from bento_gym.experiment.grid import Spec
from bento_gym.experiment.sources import file_records
from bento_gym.files import atomic_path
from bento_gym.provenance import version_of

__all__ = ["check_experiment", "dataset_record", "fingerprint", "package_version", "row_is_done"]


def package_version() -> str:
    """The installed bento-gym version (``"unknown"`` if it is not installed)."""
    return version_of("bento-gym") or "unknown"


def _settings(config: ExperimentConfig) -> dict[str, Any]:
    streams = config.streams
    operator = streams.operator + (f"-{streams.mode}" if streams.operator == "human" else "")
    record = {
        "trials": streams.trials,
        "operator": operator,
        "gvf": asdict(config.gvf),
        "run": asdict(config.run),
    }
    if streams.files:  # recorded streams: their names and SHA-256, so a changed file is seen
        record["files"] = file_records(config)
    record |= dataset_record(config)
    return json.loads(json.dumps(record))  # tuples as lists, as read back


def _read_json_object(path: Path) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(
            f"{path}: not valid JSON ({exc}); delete it or use another --out"
        ) from None
    if not isinstance(data, dict):
        raise ValueError(
            f"{path}: expected a JSON object, got {type(data).__name__}; "
            "delete it or use another --out"
        )
    return data


def dataset_record(config: ExperimentConfig) -> dict[str, str]:
    """``dataset``, ``dataset_version`` and ``dataset_checksum`` of a config's shipped dataset.

    Empty for a config without one. Recorded in ``experiment.json`` and in every results row.
    """
    if not config.streams.dataset:
        return {}
    from bento_gym.dataset import load_dataset

    dataset = load_dataset(config.streams.dataset)
    return {
        "dataset": dataset.name,
        "dataset_version": dataset.version,
        "dataset_checksum": dataset.checksum,
    }


def check_experiment(out: Path, config: ExperimentConfig) -> None:
    """Refuse to resume ``out`` with other settings; record the settings of a new one.

    The model and package versions are updated when they change (rows of the old model are
    then recomputed, their fingerprints no longer matching).

    Raises:
        ValueError: ``experiment.json`` is unreadable, is not an object or holds other
            settings, or ``out/runs`` holds rows but there is no ``experiment.json``.
    """
    path = out / "experiment.json"
    record = _settings(config)
    if path.exists():
        before = _read_json_object(path)
        for key, value in record.items():
            if before.get(key) != value:
                raise ValueError(
                    f"--out {out}: was run with a different {key} ({before.get(key)}), "
                    f"so its runs cannot be resumed with {value}; use another --out"
                )
    elif any((out / "runs").glob("*.parquet")):
        raise ValueError(
            f"--out {out}: holds rows in runs/ but no experiment.json, so their settings are "
            "unknown; use another --out"
        )
    else:
        before = {}
    record |= {"model_version": MODEL_VERSION, "package_version": package_version()}
    if before != record:
        with atomic_path(path) as tmp:
            tmp.write_text(json.dumps(record, indent=2) + "\n")


def fingerprint(spec: Spec, stream_hash: str) -> str:
    """SHA-256 (hex) of a run's whole spec, the model version and its stream's content hash."""
    text = json.dumps(
        [type(spec).__name__, asdict(spec), MODEL_VERSION, stream_hash], sort_keys=True, default=str
    )
    return hashlib.sha256(text.encode()).hexdigest()


def row_is_done(path: Path, expected: str) -> bool:
    """Whether the row file ``path`` reads back as a finished run with that fingerprint.

    A run has one row (a Horde: one per GVF); every row must carry the fingerprint.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(path)
    except (OSError, pa.ArrowException):  # missing, truncated, empty or not Parquet
        return False
    if table.num_rows < 1 or "fingerprint" not in table.column_names:
        return False
    rows = table.select(
        [c for c in ("fingerprint", "failed") if c in table.column_names]
    ).to_pylist()
    return all(row["fingerprint"] == expected and not row.get("failed", False) for row in rows)
