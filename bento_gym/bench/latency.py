"""Per-step latency, split into encode and learn, at the paper's best setting and typical TC.

A prosthesis controller runs at ~30 Hz, so the worst case matters as much as the median:
each setting runs >= 10**4 full online steps after a warm-up that compiles every kernel, and
reports the median, 99th percentile and maximum of the encode, the learner update and the
whole step, and how often the OS preempted the process meanwhile (on a shared machine those
preemptions, not the coder, make the worst case).
"""

from __future__ import annotations

import gc

from bento_gym.timing import summarize_ns

from .workloads import Setting, build, observations, time_steps

__all__ = ["SETTINGS", "report", "run"]

# The paper's best setting (12-D SKC, K=8000, eta=0.025) and two typical tile coders.
SETTINGS: tuple[Setting, ...] = (
    Setting("skc", 12, 8000, eta=0.025),
    Setting("tc", 12, 2**20, tilings=16),
    Setting("tc", 2, 2**12, tilings=8),
)
STEPS = 20_000
QUICK_STEPS = 500


def _involuntary_switches() -> int:
    """Times the OS has preempted this process so far (0 where it does not say)."""
    try:
        import resource
    except ImportError:  # not on this platform
        return 0
    return resource.getrusage(resource.RUSAGE_SELF).ru_nivcsw


def run(quick: bool = False, seed: int = 0) -> dict:
    """Latency of each of :data:`SETTINGS` over ``STEPS`` steps (``QUICK_STEPS`` if quick)."""
    n = QUICK_STEPS if quick else STEPS
    rows = []
    for setting in SETTINGS:
        gc.collect()
        coder, learner = build(setting, seed)
        xs = observations(setting.dims, 4096, seed)
        time_steps(coder, learner, xs, n=1)  # compiles and warms up
        switches = _involuntary_switches()
        samples = time_steps(coder, learner, xs, n=n, warmup=1)
        switches = _involuntary_switches() - switches
        rows.append(
            {
                "setting": setting.label(),
                "representation": setting.representation,
                "dims": setting.dims,
                "n_features": int(coder.n_features),
                "n_active": int(coder.n_active),
                **{part: summarize_ns(samples[part]) for part in ("encode", "learn", "step")},
                "preemptions": switches,
            }
        )
    return {"steps": n, "rows": rows}


def report(result: dict) -> str:
    """The latency table as text (microseconds)."""
    lines = [
        f"Per-step latency over {result['steps']:,} steps, one core (us);"
        " preempted: times the OS took the core meanwhile",
        f"{'setting':<44}{'part':>8}{'median':>10}{'p99':>10}{'max':>10}{'preempted':>11}",
    ]
    for row in result["rows"]:
        for part in ("encode", "learn", "step"):
            s = row[part]
            name, switches = (row["setting"], row["preemptions"]) if part == "encode" else ("", "")
            lines.append(
                f"{name:<44}{part:>8}{s['median_us']:>10.2f}{s['p99_us']:>10.2f}"
                f"{s['max_us']:>10.1f}{switches:>11}"
            )
    return "\n".join(lines)
