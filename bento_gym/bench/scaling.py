"""Scaling of the full online step: time per step against K and against dimensions, as a figure.

Two sweeps, each timing the full step (encode + true online TD(lambda) update) of our SKC, the
numpy argpartition SKC peer (same prototypes, same learner) and our TC:

- against the number of features K from 10**3 to 10**6 at 12 dimensions;
- against the number of dimensions from 2 to 48 at K = 8000.

:func:`plot` draws both as one PNG, log-scaled, with the paper's 100 ms budget drawn in.
"""

from __future__ import annotations

import gc
from pathlib import Path

import numpy as np

from bento_gym.paper import STEP_BUDGET_MS

from .peers import NumpySelectiveKanerva
from .workloads import Setting, build, measure_step

__all__ = ["IMPLEMENTATIONS", "plot", "report", "run"]

IMPLEMENTATIONS: dict[str, str] = {"skc": "skc", "skc-numpy": "skc", "tc": "tc"}
"""Implementations timed, each with the representation whose coder (or prototypes) it uses."""
K_SWEEP = (1_000, 3_000, 10_000, 30_000, 100_000, 300_000, 1_000_000)
DIMS_SWEEP = (2, 4, 8, 12, 16, 24, 32, 48)
QUICK_K_SWEEP = (1_000, 10_000, 100_000)
QUICK_DIMS_SWEEP = (2, 12, 48)
SWEEP_DIMS = 12
SWEEP_K = 8000


def _point(implementation: str, dims: int, k: int, quick: bool, seed: int) -> dict:
    gc.collect()
    setting = Setting(IMPLEMENTATIONS[implementation], dims, k)
    coder, learner = build(setting, seed)
    if implementation == "skc-numpy":
        low, high = np.zeros(dims), np.ones(dims)
        coder = NumpySelectiveKanerva(coder.prototypes, low, high, setting.eta)
    measure_s, min_steps, max_steps = (0.02, 5, 200) if quick else (0.5, 21, 5001)
    measured = measure_step(coder, learner, dims, measure_s, min_steps, max_steps, seed)
    return {"implementation": implementation, "dims": dims, **measured}


def run(quick: bool = False, seed: int = 0) -> dict:
    """Both sweeps for every implementation in :data:`IMPLEMENTATIONS`."""
    k_sweep, dims_sweep = (QUICK_K_SWEEP, QUICK_DIMS_SWEEP) if quick else (K_SWEEP, DIMS_SWEEP)
    points = [
        {"sweep": "n_features", **_point(impl, SWEEP_DIMS, k, quick, seed)}
        for impl in IMPLEMENTATIONS
        for k in k_sweep
    ]
    points += [
        {"sweep": "dims", **_point(impl, d, SWEEP_K, quick, seed)}
        for impl in IMPLEMENTATIONS
        for d in dims_sweep
    ]
    return {"sweep_dims": SWEEP_DIMS, "sweep_k": SWEEP_K, "points": points}


def report(result: dict) -> str:
    """Both sweeps as text: median step time (us) per implementation."""
    lines = []
    for sweep, x, title in (
        ("n_features", "n_features", f"vs K at {result['sweep_dims']}-D"),
        ("dims", "dims", f"vs dims at K={result['sweep_k']}"),
    ):
        points = [p for p in result["points"] if p["sweep"] == sweep]
        xs = sorted({p[x] for p in points})
        lines.append(f"Full step median (us) {title}")
        lines.append(f"{x:<12}" + "".join(f"{impl:>12}" for impl in IMPLEMENTATIONS))
        for value in xs:
            cells = {p["implementation"]: p["median_us"] for p in points if p[x] == value}
            lines.append(
                f"{value:<12}"
                + "".join(f"{cells.get(impl, float('nan')):>12.1f}" for impl in IMPLEMENTATIONS)
            )
    return "\n".join(lines)


def plot(result: dict, path: str | Path) -> Path:
    """Draw both sweeps into the PNG ``path`` (parents created); return the path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pandas as pd
    import seaborn as sns

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    frame = pd.DataFrame(result["points"])
    frame["median_ms"] = frame["median_us"] / 1e3
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), sharey=True)
    for ax, sweep, x, title in (
        (axes[0], "n_features", "n_features", f"{result['sweep_dims']}-D, against K"),
        (axes[1], "dims", "dims", f"K = {result['sweep_k']}, against dimensions"),
    ):
        sns.lineplot(
            data=frame[frame["sweep"] == sweep],
            x=x,
            y="median_ms",
            hue="implementation",
            hue_order=list(IMPLEMENTATIONS),
            marker="o",
            ax=ax,
        )
        ax.axhline(
            STEP_BUDGET_MS,
            color="tab:blue",
            linestyle="--",
            linewidth=1,
            label=f"{STEP_BUDGET_MS:g} ms budget",
        )
        ax.set(yscale="log", title=title, ylabel="median full step (ms)")
        if sweep == "n_features":
            ax.set(xscale="log", xlabel="features (SKC: prototypes K; TC: memory size)")
        else:
            ticks = sorted(frame.loc[frame["sweep"] == "dims", "dims"].unique())
            ax.set_xscale("log", base=2)
            ax.set_xticks(ticks, [str(t) for t in ticks], minor=False)
            ax.set_xticks([], minor=True)
            ax.set_xlabel("input dimensions")
        ax.legend(fontsize="medium")
    fig.suptitle("bento-gym bench: encode + true online TD(lambda) step, one core")
    fig.tight_layout()
    fig.savefig(path, dpi=150)  # 1650 x 690 pixels: legible when shown at half size
    plt.close(fig)
    return path
