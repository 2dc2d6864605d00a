"""The performance targets of issues 4 and 7, checked against one ``bento-gym bench`` result.

A target whose section was not run is left out; targets are reported, never asserted.
"""

from __future__ import annotations

__all__ = ["evaluate", "report"]


def _target(what: str, measured: float, goal: float, higher_is_better: bool) -> dict:
    met = measured >= goal if higher_is_better else measured <= goal
    return {"target": what, "measured": measured, "goal": goal, "met": bool(met)}


def evaluate(result: dict) -> list[dict]:
    """Each target with its measured value, goal and whether it is met."""
    out: list[dict] = []
    for row in result.get("table1", []):
        name = f"Table I {row['representation']} {row['dims']}-D"
        if row["representation"] == "skc":
            out.append(_target(f"{name}: x paper", row["ratio"], 1000.0, True))
        else:
            bound = 1.0 if row["bound"] == "memory" else 0.0
            out.append(_target(f"{name}: memory-bound (1 = yes)", bound, 1.0, True))
    for row in result.get("latency", {}).get("rows", []):
        if (row["representation"], row["dims"], row["n_features"]) == ("skc", 12, 8000):
            step = row["step"]
            out.append(_target("12-D SKC K=8000 step median us", step["median_us"], 20.0, False))
            ratio = step["p99_us"] / step["median_us"]
            out.append(_target("12-D SKC K=8000 step p99 / median", ratio, 2.0, False))
    for row in result.get("coders", {}).get("rows", []):
        if "target_us" in row:
            out.append(
                _target(
                    f"{row['name']} encode median us",
                    row["ours"]["median_us"],
                    row["target_us"],
                    False,
                )
            )
        if "target_speedup" in row and row["speedup"] is not None:
            out.append(
                _target(
                    f"{row['name']} vs {row['peer']} speed-up",
                    row["speedup"],
                    row["target_speedup"],
                    True,
                )
            )
    learner = result.get("learner", {}).get("target", {})
    if "median_us" in learner:
        what = f"learner step, {learner['n_features']:.0e} features, {learner['active']} active, us"
        out.append(_target(what, learner["median_us"], learner["limit_us"], False))
    simulation = result.get("simulation")
    if simulation is not None:
        out.append(
            _target(
                "simulated stream, x real time", simulation["speed_x"], simulation["target_x"], True
            )
        )
        if "outside_share" in simulation:
            out.append(
                _target(
                    "simulated stream, share of time outside mj_step",
                    simulation["outside_share"],
                    simulation["outside_target"],
                    False,
                )
            )
    return out


def report(targets: list[dict]) -> str:
    """The targets as text, one per line."""
    lines = ["Targets"]
    for t in targets:
        mark = "met" if t["met"] else "MISSED"
        lines.append(f"  {mark:<7}{t['target']:<60}{t['measured']:>12.2f}  (goal {t['goal']:g})")
    return "\n".join(lines)
