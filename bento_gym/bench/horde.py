"""Horde benchmark: how many GVFs one core steps within a control step, against peers and floors.

For Hordes of 1, 10, 100, 1,000 and 10,000 GVFs in 5 gamma groups (gamma 0, 0.5, 0.9, 0.97,
0.99; lambda = 0.9; 1 GVF is one group), on two feature streams encoded by our coders from
uniform observations of the unit cube (a pessimistic stream that rarely revisits features):

- ``tc``: the paper's best tile coder kind, 12-D with 32 tilings (32 active binary features),
  hashed into 8,192 features so that 10^4 GVFs' weights fit in memory (0.66 GB);
- ``skc``: 12-D SKC at K = 8000, eta = 0.025 (200 active features),

it times one :meth:`agents.Horde.step` from Python (median and p99 in ms) and reports

- the weight updates per second (GVFs x active features / median step);
- the largest measured Horde whose median step fits 33 ms (a 30 Hz control step) and 100 ms
  (the paper's budget), and a linear estimate from the largest Horde's cost per GVF;
- a plain numpy Horde (:class:`NumpyHorde`, the same exact algorithm with dense matrix ops
  over the active rows, one group after another), measured in the same run: ``ours/numpy``
  is the numpy step time over ours (the speed-up);
- a memory-bandwidth bound: the bytes a step must touch (the next state's weight rows read,
  the current state's rows read and written) divided by the copy bandwidth measured now with
  ``np.copyto`` of a 128 MB array; ``ours/bound`` is our step time over that bound.
"""

from __future__ import annotations

import gc
import time

import numpy as np

from agents import GVF, Horde
from agents.config import FLUSH_BELOW, RENORM_BELOW
from bento_gym.timing import one_core, sample_ns, summarize_ns

from .workloads import Setting, build, observations

__all__ = ["GAMMAS", "SIZES", "NumpyHorde", "make_horde", "report", "run"]

SIZES: tuple[int, ...] = (1, 10, 100, 1000, 10_000)
QUICK_SIZES: tuple[int, ...] = (1, 10, 100)
GAMMAS: tuple[float, ...] = (0.0, 0.5, 0.9, 0.97, 0.99)
LAMBDA = 0.9
BUDGETS_MS: tuple[float, ...] = (33.0, 100.0)
GOAL = {"gvfs": 10_000, "stream": "skc", "median_ms": 10.0, "vs_numpy": 30.0, "vs_bound": 3.0}
"""Issue 14: 10^4 GVFs on 200 active features within 10 ms, >= 30x numpy, within 3x the bound."""
STREAMS = {
    "tc": ("12-D TC, 32 tilings, 8192 features (32 active)", Setting("tc", 12, 8192, tilings=32)),
    "skc": ("12-D SKC K=8000, eta=0.025 (200 active)", Setting("skc", 12, 8000, eta=0.025)),
}
_ROWS = 64


def _stream(name: str, seed: int) -> tuple[int, np.ndarray]:
    """``n_features`` and ``(_ROWS, active)`` encoded indices of uniform observations."""
    obs = observations(12, _ROWS, seed)
    coder, _ = build(STREAMS[name][1], seed)
    idx = np.stack([np.asarray(coder.encode(x), dtype=np.int64) for x in obs])
    return coder.n_features, idx


def make_horde(n_gvfs: int, n_features: int, alpha: float) -> Horde:
    """``n_gvfs`` GVFs in ``k = min(n_gvfs, 5)`` gamma groups; GVF ``j`` predicts ``s{j // k}``."""
    k = min(n_gvfs, len(GAMMAS))
    return Horde(
        [
            GVF(f"s{j // k}", gamma=GAMMAS[j % k], lam=LAMBDA, alpha=alpha, n_features=n_features)
            for j in range(n_gvfs)
        ]
    )


class NumpyHorde:
    """A plain numpy Horde: the lazily scaled true online TD(lambda), one group at a time.

    Per group (GVFs sharing gamma): the trace ``e = s * e_tilde`` (dense ``(n,)``), theta
    ``W + e_tilde A`` (``W`` dense ``(n, G)``), the same algebra as :mod:`agents._kernels`,
    but every step is numpy calls over the active rows (``W[idx]``, ``W[cur] -= ...``); when
    ``s`` drops below the renormalisation threshold the rows traced since are folded densely.
    Binary features with distinct indices per state (what the bench's coders give).

    Args:
        gvfs: The questions (constant gammas; one alpha and lambda for all), as for a Horde.
    """

    def __init__(self, gvfs: list[GVF]) -> None:
        n = gvfs[0].n_features
        keys: dict[float, list[int]] = {}
        for j, g in enumerate(gvfs):
            keys.setdefault(g.gamma, []).append(j)  # type: ignore[arg-type]
        self.alpha = gvfs[0].alpha
        self.lam = gvfs[0].lam
        self.groups = []
        for gamma, cols in keys.items():
            self.groups.append(
                {
                    "gamma": gamma,
                    "cols": np.array(cols),
                    "W": np.zeros((n, len(cols))),
                    "e": np.zeros(n),
                    "traced": np.zeros(n, dtype=bool),
                    "A": np.zeros(len(cols)),
                    "s": 1.0,
                }
            )
        self.n_gvfs = len(gvfs)
        self.cur = np.zeros(0, dtype=np.int64)

    @staticmethod
    def _fold(g: dict) -> None:
        rows = np.flatnonzero(g["traced"])
        g["W"][rows] += g["e"][rows, None] * g["A"][None, :]
        g["e"][rows] *= g["s"]
        dropped = np.abs(g["e"][rows]) < FLUSH_BELOW
        g["e"][rows[dropped]] = 0.0
        g["traced"][rows[dropped]] = False
        g["s"] = 1.0
        g["A"][:] = 0.0

    @staticmethod
    def _values(g: dict, idx: np.ndarray) -> np.ndarray:
        return (g["W"][idx] + g["e"][idx, None] * g["A"][None, :]).sum(axis=0)

    def start(self, idx: np.ndarray) -> np.ndarray:
        """Enter a first state (trace cleared); every GVF's prediction."""
        out = np.empty(self.n_gvfs)
        for g in self.groups:
            g["s"] = 0.0
            self._fold(g)
            g["v"] = self._values(g, idx)
            g["v_old"] = g["v"].copy()
            g["gamma_prev"] = 1.0  # the cleared trace makes it irrelevant
            out[g["cols"]] = g["v"]
        self.cur = idx
        return out

    def step(self, cums: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """One transition into ``idx`` with per-GVF cumulants; every GVF's prediction."""
        out = np.empty(self.n_gvfs)
        cur, alpha = self.cur, self.alpha
        for g in self.groups:
            gl = g["gamma_prev"] * self.lam
            ex = g["s"] * g["e"][cur].sum()
            g["s"] *= gl
            if g["s"] < RENORM_BELOW:
                self._fold(g)
            s = g["s"]
            v_next = self._values(g, idx)
            v, v_old = g["v"], g["v_old"]
            delta = cums[g["cols"]] + g["gamma"] * v_next - v
            xc = alpha * (v - v_old)
            d_acc = (delta + v - v_old) * s
            a = alpha * (1.0 - gl * ex) / s
            g["e"][cur] += a
            g["W"][cur] -= (a * g["A"] + xc)[None, :]
            g["traced"][cur] = True
            g["A"] += d_acc
            g["gamma_prev"] = g["gamma"]
            g["v_old"] = v_next
            g["v"] = self._values(g, idx)
            out[g["cols"]] = g["v"]
        self.cur = idx
        return out


def copy_bandwidth(n_bytes: int = 128 * 2**20, repeats: int = 5) -> float:
    """Bytes per second moved by ``np.copyto`` of a large float64 array (read + write)."""
    src = np.ones(n_bytes // 8)
    dst = np.empty_like(src)
    np.copyto(dst, src)
    times = []
    for _ in range(repeats):
        start = time.perf_counter_ns()
        np.copyto(dst, src)
        times.append(time.perf_counter_ns() - start)
    return 2 * src.nbytes / (np.median(times) / 1e9)


def _bytes_per_step(horde: Horde, active: int) -> int:
    """Next state's weight records read, current state's read and written: 3 x active rows."""
    row_bytes = 8 * sum(2 + n for n in _group_sizes(horde))
    return 3 * active * row_bytes


def _group_sizes(horde: Horde) -> list[int]:
    sizes: dict[object, int] = {}
    for g in horde.gvfs:
        sizes[g.trace_key()] = sizes.get(g.trace_key(), 0) + 1
    return list(sizes.values())


def _step_times(stepper: object, step: object, idx: np.ndarray, steps: int) -> dict:
    """Duration samples of ``step(indices)`` over the stream, after starting in row 0."""
    stepper.start(idx[0])  # type: ignore[attr-defined]
    counter = iter(range(1, 10**12))
    return summarize_ns(sample_ns(lambda: step(idx[next(counter) % _ROWS]), steps, warmup=5))


def _time_ours(horde: Horde, signals: dict, idx: np.ndarray, steps: int) -> dict:
    mine = _step_times(horde, lambda x: horde.step(signals, x), idx, steps)
    if horde.diverged.any():
        raise RuntimeError(f"benchmark Horde of {len(horde.gvfs)} GVFs diverged")
    return mine


def _time(n_gvfs: int, n: int, idx: np.ndarray, quick: bool, bandwidth: float) -> dict:
    """Ours, then the numpy peer (never both in memory), on a Horde of ``n_gvfs`` GVFs."""
    active = idx.shape[1]
    steps = int(np.clip(2e8 / (n_gvfs * active * 8 * 3), 30, 100 if quick else 1000))
    horde = make_horde(n_gvfs, n, 0.1 / active)
    gvfs = horde.gvfs
    signals = {g.cumulant: float(np.sin(len(g.cumulant))) for g in gvfs}
    cums = np.array([signals[g.cumulant] for g in gvfs])
    bound_ms = _bytes_per_step(horde, active) / bandwidth * 1e3
    mine = _time_ours(horde, signals, idx, steps)
    horde = None  # free its weights before the peer allocates its own
    gc.collect()
    peer = NumpyHorde(gvfs)
    theirs = _step_times(peer, lambda x: peer.step(cums, x), idx, max(10, steps // 10))
    median_ms = mine["median_us"] / 1e3
    return {
        "gvfs": n_gvfs,
        "groups": min(n_gvfs, len(GAMMAS)),
        "median_ms": median_ms,
        "p99_ms": mine["p99_us"] / 1e3,
        "updates_per_s": n_gvfs * active / (median_ms / 1e3),
        "numpy_median_ms": theirs["median_us"] / 1e3,
        "ours_vs_numpy": theirs["median_us"] / mine["median_us"],
        "bound_ms": bound_ms,
        "ours_vs_bound": median_ms / bound_ms,
    }


def _fits(rows: list[dict]) -> dict[str, dict[str, float | int | None]]:
    largest = rows[-1]
    per_gvf_ms = largest["median_ms"] / largest["gvfs"]
    out = {}
    for budget in BUDGETS_MS:
        ok = [r["gvfs"] for r in rows if r["median_ms"] <= budget]
        out[f"{budget:g}"] = {
            "largest_measured": max(ok) if ok else None,
            "linear_estimate": int(budget / per_gvf_ms),
        }
    return out


def run(quick: bool = False, seed: int = 0) -> dict:
    """Time every Horde size on both streams; JSON-serialisable."""
    sizes = QUICK_SIZES if quick else SIZES
    result: dict = {"gammas": list(GAMMAS), "lambda": LAMBDA, "streams": {}}
    with one_core():
        bandwidth = copy_bandwidth()
        result["copy_bandwidth_gb_s"] = bandwidth / 1e9
        for name, (label, _) in STREAMS.items():
            n, idx = _stream(name, seed)
            rows = []
            for n_gvfs in sizes:
                gc.collect()
                rows.append(_time(n_gvfs, n, idx, quick, bandwidth))
            result["streams"][name] = {
                "label": label,
                "n_features": n,
                "active": int(idx.shape[1]),
                "rows": rows,
                "fits_ms": _fits(rows),
            }
    result["goal"] = _goal(result)
    return result


def _goal(result: dict) -> dict:
    goal = dict(GOAL)
    rows = [r for r in result["streams"][GOAL["stream"]]["rows"] if r["gvfs"] == GOAL["gvfs"]]
    if rows:
        r = rows[0]
        goal |= {
            "measured_ms": r["median_ms"],
            "measured_vs_numpy": r["ours_vs_numpy"],
            "measured_vs_bound": r["ours_vs_bound"],
            "met": bool(
                r["median_ms"] <= GOAL["median_ms"]
                and r["ours_vs_numpy"] >= GOAL["vs_numpy"]
                and r["ours_vs_bound"] <= GOAL["vs_bound"]
            ),
        }
    return goal


def report(result: dict) -> str:
    """The Horde tables as text."""
    lines = [
        f"Horde step, one core, {len(result['gammas'])} gamma groups {result['gammas']}, "
        f"lambda={result['lambda']}; copy bandwidth {result['copy_bandwidth_gb_s']:.1f} GB/s"
    ]
    head = (
        f"{'GVFs':>7}{'median ms':>11}{'p99 ms':>9}{'updates/s':>11}{'numpy ms':>10}"
        f"{'ours/numpy':>12}{'bound ms':>10}{'ours/bound':>12}"
    )
    for stream in result["streams"].values():
        lines += [stream["label"], head]
        for r in stream["rows"]:
            lines.append(
                f"{r['gvfs']:>7,}{r['median_ms']:>11.3f}{r['p99_ms']:>9.3f}"
                f"{r['updates_per_s']:>11.2e}{r['numpy_median_ms']:>10.3f}"
                f"{r['ours_vs_numpy']:>11.1f}x{r['bound_ms']:>10.3f}{r['ours_vs_bound']:>11.2f}x"
            )
        for budget, fit in stream["fits_ms"].items():
            lines.append(
                f"  fits {budget} ms: largest measured {fit['largest_measured']}, "
                f"linear estimate {fit['linear_estimate']:,} GVFs"
            )
    g = result["goal"]
    if "met" in g:
        verdict = "meets" if g["met"] else "MISSES"
        lines.append(
            f"goal: {g['gvfs']:,} GVFs on {g['stream']} <= {g['median_ms']:g} ms, "
            f">= {g['vs_numpy']:g}x numpy, <= {g['vs_bound']:g}x bound: "
            f"{g['measured_ms']:.2f} ms, {g['measured_vs_numpy']:.1f}x, "
            f"{g['measured_vs_bound']:.2f}x ({verdict})"
        )
    return "\n".join(lines)
