"""The performance targets (issue 17), checked against one ``bento-gym bench`` result.

Every coder target is a ratio of two times measured in the same run (ours against a peer,
against our own online encode, or against a compute floor), so it should hold on any x86-64
CPU; Table I compares with the paper's figures. A target whose section was not run, or whose
peer is missing, is left out; targets are reported, never asserted.
"""

from __future__ import annotations

from bento_gym.paper import TABLE1_MIN_RATIO, TABLE1_TARGETS

__all__ = ["evaluate", "report"]


def _target(what: str, measured: float, goal: float, higher_is_better: bool) -> dict:
    met = measured >= goal if higher_is_better else measured <= goal
    return {
        "target": what,
        "measured": measured,
        "goal": goal,
        "direction": ">=" if higher_is_better else "<=",
        "met": bool(met),
    }


def _table1(rows: list[dict]) -> list[dict]:
    out = []
    for row in rows:
        name = (
            f"Table I {row['limits']['budget_ms']:.4g} ms {row['representation']} {row['dims']}-D"
        )
        if TABLE1_TARGETS[row["representation"]] == "x paper":
            out.append(_target(f"{name}: x paper", row["ratio"], TABLE1_MIN_RATIO, True))
        else:
            bound = 1.0 if row["bound"] == "memory" else 0.0
            out.append(_target(f"{name}: memory-bound (1 = yes)", bound, 1.0, True))
    return out


def _coders(coders: dict) -> list[dict]:
    out = []
    for row in coders.get("rows", []):
        if "target_speedup" in row and row["speedup"] is not None:
            what = f"{row['name']} vs {row['peer']}, x faster"
            out.append(_target(what, row["speedup"], row["target_speedup"], True))
    for row in coders.get("floors", []):
        if "target" in row:
            out.append(
                _target(f"{row['name']} ours / floor", row["over_floor"], row["target"], False)
            )
    batch = coders.get("batch")
    if batch is not None:
        what = f"{batch['name']} batch vs online per observation, x faster"
        out.append(_target(what, batch["speedup"], batch["target"], True))
    return out


def evaluate(result: dict) -> list[dict]:
    """Each target with its measured value, goal, direction and whether it is met."""
    out = _table1(result.get("table1", []))
    for row in result.get("latency", {}).get("rows", []):
        if (row["representation"], row["dims"], row["n_features"]) == ("skc", 12, 8000):
            step = row["step"]
            ratio = step["p99_us"] / step["median_us"]
            out.append(_target("12-D SKC K=8000 step p99 / median", ratio, 2.0, False))
    out.extend(_coders(result.get("coders", {})))
    learner = result.get("learner", {}).get("target", {})
    if "median_us" in learner:
        what = f"learner step, {learner['n_features']:.0e} features, {learner['active']} active, us"
        out.append(_target(what, learner["median_us"], learner["limit_us"], False))
        if "over_run" in learner:
            what = f"learner step / compiled run per step, {learner['n_features']:.0e} features"
            out.append(_target(what, learner["over_run"], learner["over_run_limit"], False))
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
    first = result.get("first_run", {})
    if "median_ratio" in first and not first["quick"]:  # a quick pair's config is not the target's
        what = "first run: cold / warm quickstart, median of pairs"
        out.append(_target(what, first["median_ratio"], first["max_ratio"], False))
    return out


def report(targets: list[dict]) -> str:
    """The targets as text, one per line."""
    lines = ["Targets (ratios measured in this run)"]
    for t in targets:
        mark = "met" if t["met"] else "MISSED"
        goal = f"(goal {t['direction']} {t['goal']:g})"
        lines.append(f"  {mark:<7}{t['target']:<66}{t['measured']:>10.2f}  {goal}")
    return "\n".join(lines)
