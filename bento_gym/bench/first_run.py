"""First run: the quickstart on a cold numba cache against the same run warm, in pairs.

Each pair runs ``bento-gym run configs/quickstart.toml --quiet`` (simulation, 138 runs and
figures) in a subprocess with a fresh ``NUMBA_CACHE_DIR`` (cold: every kernel compiles), then
once more with the same cache (warm), on every core of the machine: its subprocesses leave
the bench's one-core pinning. A machine's speed can drift within minutes, so the target is the
median of the pairs' own cold / warm ratios (:data:`MAX_RATIO`), each pair measured back to
back. A pair takes about half a minute on two cores. ``quick`` runs one pair of a much smaller
config (the same compiling, little else), whose ratio says nothing of the target.
"""

from __future__ import annotations

import contextlib
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

__all__ = ["MAX_RATIO", "PAIRS", "QUICK_CONFIG", "report", "run"]

MAX_RATIO = 1.5
"""A cold quickstart may take at most this many times a warm one (issue 16)."""

PAIRS = 3
"""Cold/warm pairs of a full run."""

QUICK_CONFIG = """
[experiment]
name = "first-run-quick"
[streams]
seeds = [0]
trials = 2
[sensors]
subsets = ["2d"]
[tile_coding]
tiles = [4]
tilings = [4]
memory = [256]
[selective_kanerva]
prototypes = [200]
[run]
timing_steps = 20
timing_warmup = 2
"""
"""The quick pair's config: one tile coder and one SKC coder on a two-trial stream."""


def _quickstart() -> Path | None:
    """``configs/quickstart.toml`` of the checkout the package runs from, or of the cwd."""
    here = Path(__file__).resolve().parents[2] / "configs" / "quickstart.toml"
    for path in (here, Path.cwd() / "configs" / "quickstart.toml"):
        if path.is_file():
            return path
    return None


def _all_cores() -> None:
    with contextlib.suppress(AttributeError, OSError):
        os.sched_setaffinity(0, range(os.cpu_count() or 1))


def _timed_run(config: Path, out: Path, cache: Path) -> float:
    """Seconds of ``bento-gym run config --out out --quiet`` with ``cache`` as numba's cache."""
    env = os.environ | {"NUMBA_CACHE_DIR": str(cache)}
    cli = (sys.executable, "-m", "bento_gym.cli")
    command = [*cli, "run", str(config), "--out", str(out), "--quiet"]
    started = time.perf_counter()
    done = subprocess.run(command, env=env, capture_output=True, text=True, preexec_fn=_all_cores)
    seconds = time.perf_counter() - started
    if done.returncode != 0:
        raise RuntimeError(f"first_run: {' '.join(command)} failed: {done.stderr.strip()[-500:]}")
    return seconds


def run(quick: bool = False) -> dict:
    """Time cold and warm runs of the quickstart (``quick``: one pair of a small config).

    Returns:
        ``{"config", "quick", "pairs": [{"cold_s", "warm_s", "ratio"}, ...], "median_cold_s",
        "median_warm_s", "median_ratio", "max_ratio"}``, or ``{"skipped": reason}`` where no
        ``configs/quickstart.toml`` is found.
    """
    with tempfile.TemporaryDirectory(prefix="bento-first-run-") as tmp:
        root = Path(tmp)
        if quick:
            config = root / "quick.toml"
            config.write_text(QUICK_CONFIG)
        else:
            found = _quickstart()
            if found is None:
                return {"skipped": "no configs/quickstart.toml beside the package or in the cwd"}
            config = found
        pairs = []
        for k in range(1 if quick else PAIRS):
            cache = root / f"cache{k}"
            cold = _timed_run(config, root / f"cold{k}", cache)
            warm = _timed_run(config, root / f"warm{k}", cache)
            pairs.append({"cold_s": cold, "warm_s": warm, "ratio": cold / warm})
    return {
        "config": "quick" if quick else str(config),
        "quick": quick,
        "pairs": pairs,
        "median_cold_s": statistics.median(p["cold_s"] for p in pairs),
        "median_warm_s": statistics.median(p["warm_s"] for p in pairs),
        "median_ratio": statistics.median(p["ratio"] for p in pairs),
        "max_ratio": MAX_RATIO,
    }


def report(result: dict) -> str:
    """The pairs and their median, as text."""
    if "skipped" in result:
        return f"First run: skipped ({result['skipped']})"
    what = "a small config (quick)" if result["quick"] else "the quickstart"
    lines = [f"First run: {what}, cold numba cache then warm, all cores"]
    lines.append("  cold s   warm s  ratio")
    for pair in result["pairs"]:
        lines.append(f"  {pair['cold_s']:6.1f}   {pair['warm_s']:6.1f}  {pair['ratio']:5.2f}")
    lines.append(
        f"  median {result['median_cold_s']:.1f} s cold, {result['median_warm_s']:.1f} s warm: "
        f"{result['median_ratio']:.2f}x (goal <= {result['max_ratio']:g}x)"
    )
    return "\n".join(lines)
