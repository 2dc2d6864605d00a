"""Fig. 4's configuration labels: beside their points, never on top of one another."""

import itertools

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from bento_gym.experiment.figures import _annotate_tc


def _best(rng: np.random.Generator) -> pd.DataFrame:
    """Winning tile coders at three sizes x three dims, their errors a hair apart at each size."""
    rows = []
    for n_features, dims in itertools.product((512, 4096, 65536), (2, 8, 12)):
        rows.append(
            {
                "representation": "tc",
                "dims": dims,
                "n_features": n_features,
                "mae": 1.3 + 0.002 * dims + 0.001 * rng.random(),
                "tiles": 8,
                "tilings": 32,
                "memory": n_features,
                "offsets": "asymmetric",
            }
        )
    return pd.DataFrame(rows)


def test_labels_stack_apart_and_stay_inside_the_axes():
    best = _best(np.random.default_rng(0))
    fig = Figure(figsize=(5, 4), layout="constrained")
    ax = fig.subplots()
    ax.plot(best["n_features"], best["mae"], "o")
    ax.set_xscale("log")
    ax.set_ylim(1.2, 2.6)
    fig.draw_without_rendering()
    _annotate_tc(ax, best, "mae")
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    boxes = [text.get_window_extent(renderer) for text in ax.texts]
    assert len(boxes) == len(best)  # one label per point
    for a, b in itertools.combinations(boxes, 2):
        assert not a.overlaps(b), (a, b)
    frame = ax.get_window_extent(renderer)
    for box in boxes:
        assert frame.x0 <= box.x0 and box.x1 <= frame.x1  # the rightmost sit left of their points
    assert [t.get_text() for t in ax.texts] == ["8x32"] * len(best)
