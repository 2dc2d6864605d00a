"""Learner benchmark: true online TD(lambda) step time against the number of features.

For ``n_features`` from 10^3 to 10^7, with 32 active binary features (a tile coder) and 200
active real-valued ones (SKC at K = 8000, eta = 0.025), it times

- ``sparse step``: one :meth:`agents.TrueOnlineTD.step` call from Python (what an online
  controller pays),
- ``sparse run``: the per-step cost of :meth:`agents.TrueOnlineTD.run` over 4096-step
  chunks (one compiled call each; its input validation included),
- ``dense step``: the plain dense true online TD(lambda) (numba, every weight and trace
  entry touched each step), in the same process,

at the paper's gamma = 0.9, lambda = 0.99, alpha = 0.1 / active. Active indices are uniform
over all features, the worst case for caches (a real stream revisits features). The sparse
cost is flat in ``n_features`` apart from cache misses (at 200 active and >= 10^5 features
each step waits on ~200 random memory reads); the dense cost grows linearly. Medians and
99th percentiles in microseconds; ``run`` reports those of 9 chunks (3 if quick).
"""

from __future__ import annotations

import gc
import time

import numba
import numpy as np

from bento_gym.jit import CACHE
from bento_gym.timing import one_core, sample_ns, summarize_ns

from .workloads import GAMMA, LAMBDA

__all__ = ["ACTIVE", "N_FEATURES", "report", "run"]

N_FEATURES: tuple[int, ...] = (10**3, 10**4, 10**5, 10**6, 10**7)
QUICK_N_FEATURES: tuple[int, ...] = (10**3, 10**5)
ACTIVE: tuple[int, ...] = (32, 200)
TARGET_US = 3.0
"""DESIGN.md: a learner step at 10^6 features with 32 active takes at most 3 us."""
OVER_RUN = 1.5
"""Issue 17: that step within 1.5x of the compiled ``run``'s time per step (a ratio)."""


@numba.njit(cache=CACHE)
def _dense_step(theta, e, x, x_next, next_idx, next_val, scal, c, gamma):
    """Plain dense true online TD(lambda); ``scal`` = [v_old, gamma_cur, alpha, lam]."""
    for j in range(next_idx.shape[0]):
        x_next[next_idx[j]] += next_val[j]
    v = 0.0
    v_next = 0.0
    ex = 0.0
    for i in range(theta.shape[0]):
        v += theta[i] * x[i]
        v_next += theta[i] * x_next[i]
        ex += e[i] * x[i]
    gl = scal[1] * scal[3]
    alpha = scal[2]
    k = alpha * (1.0 - gl * ex)
    delta = c + gamma * v_next - v
    c_e = delta + v - scal[0]
    c_x = alpha * (v - scal[0])
    pred = 0.0
    for i in range(theta.shape[0]):
        e[i] = gl * e[i] + k * x[i]
        theta[i] += c_e * e[i] - c_x * x[i]
        pred += theta[i] * x_next[i]
    scal[0] = v_next
    scal[1] = gamma
    return pred


class _Dense:
    """Driver of :func:`_dense_step`: keeps the current and next dense feature vectors."""

    def __init__(self, n: int, alpha: float) -> None:
        self.theta = np.zeros(n)
        self.e = np.zeros(n)
        self.x = np.zeros(n)
        self.x_next = np.zeros(n)
        self.cur: np.ndarray = np.zeros(0, np.int64)
        self.scal = np.array([0.0, 0.0, alpha, LAMBDA])

    def step(self, c: float, idx: np.ndarray, val: np.ndarray) -> float:
        pred = _dense_step(self.theta, self.e, self.x, self.x_next, idx, val, self.scal, c, GAMMA)
        self.x[self.cur] = 0.0
        self.x, self.x_next, self.cur = self.x_next, self.x, idx
        return pred


def _stream(n: int, m: int, rows: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, n, size=(rows, m))
    vals = np.tile(np.linspace(1.0, 1.0 / m, m), (rows, 1)) if m > 32 else None
    return idx, vals, np.sin(np.arange(rows) / 50.0)


def _time_sparse(n: int, m: int, steps: int, chunks: int, seed: int) -> dict[str, dict[str, float]]:
    from agents import TrueOnlineTD

    rows = 4096
    idx, vals, cum = _stream(n, m, rows, seed)
    learner = TrueOnlineTD(n, alpha=0.1 / m, lam=LAMBDA)
    learner.run(idx, cum, GAMMA, vals)  # compiles and warms the kernels
    counter = iter(range(10**12))

    def one() -> None:
        t = next(counter) % rows
        learner.step(cum[t], GAMMA, idx[t], None if vals is None else vals[t])

    step = summarize_ns(sample_ns(one, steps, warmup=200))
    per_chunk = []
    for _ in range(chunks):
        start = time.perf_counter_ns()
        learner.run(idx, cum, GAMMA, vals)
        per_chunk.append((time.perf_counter_ns() - start) / rows)
    per_step = summarize_ns(np.array(per_chunk))
    out = {"sparse step": step, "sparse run": per_step}
    if learner.diverged:
        raise RuntimeError(f"benchmark learner diverged at n={n}, m={m}")
    return out


def _time_dense(n: int, m: int, steps: int, seed: int) -> dict[str, float]:
    rows = 512
    idx, vals, cum = _stream(n, m, rows, seed)
    ones = np.ones(m)
    dense = _Dense(n, 0.1 / m)
    dense.step(0.0, idx[0], ones if vals is None else vals[0])
    counter = iter(range(1, 10**12))

    def one() -> None:
        t = next(counter) % rows
        dense.step(cum[t], idx[t], ones if vals is None else vals[t])

    return summarize_ns(sample_ns(one, steps, warmup=3))


def _agreement(seed: int) -> float:
    """Largest |sparse - dense| prediction over 2000 steps at 10^3 features (a sanity check)."""
    from agents import TrueOnlineTD

    idx, _, cum = _stream(1000, 32, 2000, seed)
    sparse = TrueOnlineTD(1000, alpha=0.1 / 32, lam=LAMBDA).run(idx, cum, GAMMA)
    dense = _Dense(1000, 0.1 / 32)
    ones = np.ones(32)
    preds = [dense.step(0.0, idx[0], ones)] + [
        dense.step(cum[t], idx[t], ones) for t in range(1, 2000)
    ]
    return float(np.abs(sparse - np.array(preds)).max())


def run(quick: bool = False, seed: int = 0) -> dict:
    """Time sparse and dense steps for every (n_features, active) pair; JSON-serialisable."""
    sizes = QUICK_N_FEATURES if quick else N_FEATURES
    steps = 2000 if quick else 20_000
    rows = []
    with one_core():
        for m in ACTIVE:
            for n in sizes:
                gc.collect()
                timed = _time_sparse(n, m, steps, 3 if quick else 9, seed)
                dense_steps = int(np.clip(2e8 / (n * 8), 5, steps // 4 if quick else steps // 2))
                timed["dense step"] = _time_dense(n, m, dense_steps, seed)
                gc.collect()
                rows.append({"n_features": n, "active": m, **timed})
    at_target = [r for r in rows if r["active"] == 32 and r["n_features"] == 10**6]
    target = {"n_features": 10**6, "active": 32, "limit_us": TARGET_US}
    if at_target:
        median = at_target[0]["sparse step"]["median_us"]
        run_us = at_target[0]["sparse run"]["median_us"]
        target |= {
            "median_us": median,
            "meets": bool(median <= TARGET_US),
            "run_us": run_us,
            "over_run": median / run_us,
            "over_run_limit": OVER_RUN,
        }
    flat = {}
    for m in ACTIVE:
        mine = [r for r in rows if r["active"] == m]
        flat[str(m)] = mine[-1]["sparse run"]["median_us"] / mine[0]["sparse run"]["median_us"]
    return {
        "gamma": GAMMA,
        "lambda": LAMBDA,
        "rows": rows,
        "target": target,
        "sparse_run_ratio_largest_to_smallest": flat,
        "max_abs_diff_sparse_vs_dense": _agreement(seed),
    }


def report(result: dict) -> str:
    """The timing table as text (microseconds per step)."""
    kinds = ("sparse step", "sparse run", "dense step")
    head = f"{'n_features':>12}{'active':>8}" + "".join(
        f"{k + ' med':>16}{'p99':>10}" for k in kinds
    )
    lines = [
        "True online TD(lambda) time per step (us), one core, "
        f"gamma={result['gamma']}, lambda={result['lambda']}",
        head,
    ]
    for r in result["rows"]:
        cells = "".join(f"{r[k]['median_us']:>16.2f}{r[k]['p99_us']:>10.2f}" for k in kinds)
        lines.append(f"{r['n_features']:>12,}{r['active']:>8}{cells}")
    t = result["target"]
    if "median_us" in t:
        verdict = "meets" if t["meets"] else "MISSES"
        lines.append(
            f"target: step at {t['n_features']:,} features, {t['active']} active "
            f"<= {t['limit_us']} us: median {t['median_us']:.2f} us ({verdict}); "
            f"{t['over_run']:.2f}x the compiled run per step ({t['run_us']:.2f} us, "
            f"goal <= {t['over_run_limit']}x)"
        )
    ratios = ", ".join(
        f"{m} active x{v:.2f}" for m, v in result["sparse_run_ratio_largest_to_smallest"].items()
    )
    lines.append(f"sparse run cost, largest / smallest n_features: {ratios}")
    lines.append(f"max |sparse - dense| prediction: {result['max_abs_diff_sparse_vs_dense']:.2e}")
    return "\n".join(lines)
