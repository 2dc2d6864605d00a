"""``bento-gym bench``: Table I by search, per-step latency, peers and scaling, on one core.

Runs the measurement modules of :mod:`bento_gym.bench` in this process, pinned to one core
with numba on one thread, prints each one's table and the targets, and optionally writes
everything as JSON (``--json``) and the scaling figure as PNG (``--figure``, by default
``bench_scaling.png`` next to the JSON).
"""

from __future__ import annotations

import argparse
import datetime
import importlib
import importlib.metadata
import json
import os
import platform
import time
from pathlib import Path

from bento_gym.files import atomic_path

__all__ = ["SECTIONS", "configure", "main"]

SECTIONS = ("table1", "latency", "coders", "learner", "simulation", "scaling", "horde")


def _sections(text: str) -> list[str]:
    names = [name.strip() for name in text.split(",") if name.strip()]
    unknown = [name for name in names if name not in SECTIONS]
    if unknown or not names:
        raise argparse.ArgumentTypeError(
            f"--only takes a comma-separated subset of {','.join(SECTIONS)}, got {text!r}"
        )
    return [name for name in SECTIONS if name in names]


def _positive(text: str) -> float:
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"--memory-gib must be > 0, got {text!r}")
    return value


def configure(parser: argparse.ArgumentParser) -> None:
    """Add this subcommand's arguments to ``parser``."""
    parser.add_argument(
        "--only",
        type=_sections,
        default=list(SECTIONS),
        metavar="LIST",
        help=f"comma-separated sections to run (default: all of {','.join(SECTIONS)})",
    )
    parser.add_argument(
        "--quick", action="store_true", help="shrink every measurement (well under a minute)"
    )
    parser.add_argument("--json", type=Path, metavar="PATH", help="write all results as JSON")
    parser.add_argument(
        "--figure",
        type=Path,
        metavar="PATH",
        help="scaling figure PNG (default: bench_scaling.png next to --json)",
    )
    parser.add_argument(
        "--memory-gib",
        type=_positive,
        default=None,
        metavar="GIB",
        help="cap on the memory the Table I search may use (default: 4, or 1/32 with --quick)",
    )


def _version(distribution: str) -> str | None:
    try:
        return importlib.metadata.version(distribution)
    except importlib.metadata.PackageNotFoundError:
        return None


def _meta(quick: bool, sections: list[str]) -> dict:
    import numba
    import numpy

    cpu = platform.processor()
    try:
        with open("/proc/cpuinfo") as info:
            cpu = next(line.split(":", 1)[1].strip() for line in info if "model name" in line)
    except (OSError, StopIteration):
        pass
    return {
        "quick": quick,
        "sections": sections,
        "started": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "cpu": cpu,
        "cpus_on_machine": os.cpu_count(),
        "numba_threads": numba.get_num_threads(),
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "numba": numba.__version__,
        "pyfixedreps": _version("pyfixedreps-andnp"),
        "load_average_start": list(os.getloadavg()),
    }


def main(args: argparse.Namespace) -> int:
    """Run the chosen benchmarks, print their tables, write the JSON and the figure."""
    from bento_gym.bench import targets
    from bento_gym.bench.timing import one_core

    started = time.perf_counter()
    with one_core() as core:
        result: dict = {"meta": {**_meta(args.quick, args.only), "core": core}}
        for name in args.only:
            module = importlib.import_module(f"bento_gym.bench.{name}")
            if name == "table1" and args.memory_gib is not None:
                result[name] = module.run(args.quick, memory_bytes=int(args.memory_gib * 2**30))
            else:
                result[name] = module.run(args.quick)
            print(module.report(result[name]), end="\n\n", flush=True)
    result["targets"] = targets.evaluate(result)
    print(targets.report(result["targets"]), flush=True)

    figure = args.figure or (args.json.parent / "bench_scaling.png" if args.json else None)
    if "scaling" in result and figure is not None:
        from bento_gym.bench.scaling import plot

        result["scaling"]["figure"] = str(plot(result["scaling"], figure))
        print(f"figure: {figure}")
    elif args.figure is not None:
        print("no figure: the scaling section was not run (see --only)")
    result["meta"]["seconds"] = time.perf_counter() - started
    result["meta"]["load_average_end"] = list(os.getloadavg())
    if args.json is not None:
        with atomic_path(args.json) as partial:
            partial.write_text(json.dumps(result, indent=1, allow_nan=False) + "\n")
        print(f"json: {args.json}")
    load = result["meta"]["load_average_start"][0]
    if load > 1.0:
        print(f"note: measured under load (1-min load average {load:.2f}); numbers are noisy")
    return 0
