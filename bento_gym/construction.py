"""How an experiment's streams are built from simulated sessions: ``sessions`` or ``reshuffle``.

* ``sessions``: every stream seed is its own simulated session (its own trial order, sensor
  noise, operator variability and servo warm-up), as :func:`bento_gym.recording.simulate_streams`
  writes them.
* ``reshuffle``: the paper's method (section IV: "the order in which each trial was presented
  could and was randomly shuffled"). ONE session is simulated (seed ``session``) and every
  stream is that session's trials in an order drawn from the stream seed. Slow signals that
  drift over a session (servo temperatures) then jump between trials instead of rising
  smoothly with the stream's clock.

A reshuffled stream keeps each trial's rows exactly; ``time`` is re-laid at the control rate
from the session's first time stamp, ``trial`` keeps the session's trial numbers, and its
``attrs`` record ``construction``, ``session``, ``trial_order`` and the model version.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

import numpy as np
import pandas as pd

from bento_gym.arm import CONTROL_HZ, MODEL_VERSION
from bento_gym.recording import simulate_streams
from bento_gym.streams import read_stream, read_stream_metadata, stream_path, write_stream

__all__ = ["CONSTRUCTIONS", "build_streams", "reshuffle", "reshuffled_path"]

CONSTRUCTIONS: tuple[str, ...] = ("sessions", "reshuffle")
"""Ways to build an experiment's streams (see the module docstring)."""


def reshuffle(session: pd.DataFrame, seed: int) -> pd.DataFrame:
    """The trials of ``session`` in the order drawn from ``seed`` (see the module docstring).

    Args:
        session: A validated stream holding whole trials.
        seed: Seeds the permutation of the trials.

    Returns:
        A stream in the same schema with the trials reordered.
    """
    trials = pd.unique(session["trial"])
    order = np.random.default_rng(seed).permutation(len(trials))
    groups = dict(tuple(session.groupby("trial", sort=False)))
    out = pd.concat([groups[trials[i]] for i in order], ignore_index=True)
    out["time"] = session["time"].iloc[0] + np.arange(len(out), dtype=np.float64) / CONTROL_HZ
    landed = session.attrs.get("landed")
    out.attrs.update(session.attrs)
    out.attrs.update(
        construction="reshuffle",
        session=session.attrs.get("seed"),
        seed=int(seed),
        trial_order=[int(trials[i]) for i in order],
    )
    if landed is not None:
        out.attrs["landed"] = [landed[i] for i in order]
    return out


def reshuffled_path(
    out_dir: str | os.PathLike[str], session_path: str | os.PathLike[str], seed: int
) -> Path:
    """Where :func:`build_streams` writes the reshuffle of ``session_path`` drawn from ``seed``.

    ``out_dir/<session file name>_reshuffle{seed}.parquet``.
    """
    return Path(out_dir) / f"{Path(session_path).stem}_reshuffle{seed}.parquet"


def _cached(path: Path, session: int) -> bool:
    if not path.is_file():
        return False
    try:
        meta = read_stream_metadata(path)
    except (OSError, ValueError):
        return False
    return (meta.get("model_version"), meta.get("construction"), meta.get("session")) == (
        MODEL_VERSION,
        "reshuffle",
        session,
    )


def build_streams(
    construction: str,
    seeds: Iterable[int],
    trials: int,
    out_dir: str | os.PathLike[str],
    *,
    session: int = 0,
    jobs: int | None = None,
    operator: str = "scripted",
    mode: str | None = None,
    sessions: dict[int, Path] | None = None,
) -> list[Path]:
    """The stream files of ``seeds`` built by ``construction``, simulated or reused.

    Args:
        construction: One of :data:`CONSTRUCTIONS`.
        seeds: Stream seeds.
        trials: Trials per stream (``reshuffle``: in the one session).
        out_dir: Directory of the files (created if missing).
        session: ``reshuffle``: seed of the one simulated session.
        jobs: Worker processes for simulating.
        operator: Who does the trials (see :func:`bento_gym.recording.simulate_streams`).
        mode: The human operator's control mode.
        sessions: Session files to use instead of simulating (by seed), e.g. a dataset's.

    Returns:
        The files' paths, in the order of ``seeds``.

    Raises:
        ValueError: An unknown construction.
    """
    seeds = [int(s) for s in seeds]
    simulate = {"jobs": jobs, "operator": operator, "mode": mode}
    if construction == "sessions":
        if sessions is not None:
            return [sessions[seed] for seed in seeds]
        return simulate_streams(seeds, trials, out_dir, **simulate)
    if construction != "reshuffle":
        raise ValueError(
            f"construction: expected one of {', '.join(CONSTRUCTIONS)}, got {construction!r}"
        )
    if sessions is not None:
        source = sessions[session]
    else:
        source = stream_path(out_dir, session, trials, operator, mode)
    paths = [reshuffled_path(out_dir, source, seed) for seed in seeds]
    todo = [(s, p) for s, p in zip(seeds, paths, strict=True) if not _cached(p, session)]
    if todo:
        if sessions is None:
            simulate_streams([session], trials, out_dir, **simulate)
        base = read_stream(source)
        for seed, path in todo:
            write_stream(reshuffle(base, seed), path)
    return paths
