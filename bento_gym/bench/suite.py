"""The whole benchmark: run the chosen sections pinned to one core, with the machine recorded.

:func:`run_sections` is what ``bento-gym bench`` calls; it returns one JSON-serialisable dict
with a ``meta`` entry (CPU, versions, load, core), one entry per section and the ``targets``.
"""

from __future__ import annotations

import datetime
import importlib
import os
import time
from collections.abc import Callable, Sequence

from bento_gym.provenance import library_versions, machine, version_of
from bento_gym.timing import one_core

__all__ = ["SECTIONS", "run_sections"]

SECTIONS = (
    "table1",
    "latency",
    "coders",
    "learner",
    "simulation",
    "scaling",
    "horde",
    "first_run",
)
"""Measurement modules of :mod:`bento_gym.bench`, in the order they run."""


def _meta(quick: bool, sections: Sequence[str]) -> dict:
    import numba

    from bento_gym.bench.cpu import cpu_target

    about = machine()
    return {
        "quick": quick,
        "sections": list(sections),
        "started": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "cpu": about["cpu"],
        "cpu_target": cpu_target(),
        "cpus_on_machine": about["cpus_on_machine"],
        "numba_threads": numba.get_num_threads(),
        **library_versions(),
        "pyfixedreps": version_of("pyfixedreps-andnp"),
        "faiss": version_of("faiss-cpu"),
        "load_average_start": about["load_average"],
    }


def run_sections(
    sections: Sequence[str],
    quick: bool = False,
    memory_bytes: int | None = None,
    on_section: Callable[[str, str], None] | None = None,
) -> dict:
    """Run the benchmark sections in this process, pinned to one core.

    Args:
        sections: Names from :data:`SECTIONS`.
        quick: Shrink every measurement.
        memory_bytes: Cap on the memory the Table I search may use (its default if None).
        on_section: Called with each section's name and report text as it finishes.

    Returns:
        ``{"meta": ..., <section>: ..., "targets": ...}``.
    """
    from bento_gym.bench import targets

    started = time.perf_counter()
    with one_core() as core:
        result: dict = {"meta": {**_meta(quick, sections), "core": core}}
        for name in sections:
            module = importlib.import_module(f"bento_gym.bench.{name}")
            if name == "table1" and memory_bytes is not None:
                result[name] = module.run(quick, memory_bytes=memory_bytes)
            else:
                result[name] = module.run(quick)
            if on_section is not None:
                on_section(name, module.report(result[name]))
    result["targets"] = targets.evaluate(result)
    result["meta"]["seconds"] = time.perf_counter() - started
    result["meta"]["load_average_end"] = list(os.getloadavg())
    return result
