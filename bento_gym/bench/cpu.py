"""Which CPU a benchmark ran on and what numba compiles for it: model, SIMD level, clock."""

from __future__ import annotations

from pathlib import Path

from bento_gym.provenance import cpu_model

__all__ = ["cpu_target", "describe"]

_SIMD_LEVELS = ("avx512f", "avx2", "avx", "sse4.2")
_FREQ = Path("/sys/devices/system/cpu/cpu0/cpufreq")


def _clock_mhz() -> dict[str, float | None]:
    """Current clock from /proc/cpuinfo and the maximum from cpufreq, in MHz (None if hidden)."""
    current = None
    try:
        with open("/proc/cpuinfo") as info:
            line = next((line for line in info if line.startswith("cpu MHz")), None)
        current = None if line is None else float(line.split(":", 1)[1])
    except (OSError, ValueError):
        pass
    try:
        maximum = int((_FREQ / "cpuinfo_max_freq").read_text()) / 1e3
    except (OSError, ValueError):
        maximum = None
    return {"clock_mhz": current, "max_clock_mhz": maximum}


def cpu_target() -> dict[str, object]:
    """The CPU model, the LLVM target numba compiles for, its SIMD level and the clock.

    ``numba_cpu`` is ``NUMBA_CPU_NAME`` when set, else LLVM's host CPU name; ``simd`` is the
    widest of AVX-512F, AVX2, AVX and SSE4.2 among the host features LLVM reports.
    """
    import llvmlite.binding as llvm
    import numba

    features = {name for name, on in llvm.get_host_cpu_features().items() if on}
    simd = next((level for level in _SIMD_LEVELS if level in features), "none")
    return {
        "model": cpu_model(),
        "numba_cpu": numba.config.CPU_NAME or llvm.get_host_cpu_name(),
        "simd": simd,
        "fma": "fma" in features,
        "avx512": sorted(f for f in features if f.startswith("avx512")),
        **_clock_mhz(),
    }


def describe(target: dict[str, object]) -> str:
    """One line naming the CPU, numba's target, the SIMD level and the clock."""
    clock = target["clock_mhz"]
    clock_text = "clock not readable" if clock is None else f"{clock:.0f} MHz now"
    if target["max_clock_mhz"] is not None:
        clock_text += f", max {target['max_clock_mhz']:.0f} MHz"
    fma = " + FMA" if target["fma"] else ""
    return (
        f"CPU {target['model']}; numba targets {target['numba_cpu']} ({target['simd']}{fma});"
        f" {clock_text}"
    )
