"""agents: learners on sparse features (true online TD(lambda)), GVFs and a Horde.

- :class:`TrueOnlineTD`, :class:`SharedTraceTD`: true online TD(lambda), O(active) per step
  (:mod:`agents.td` documents the semantics, the lazy trace and divergence).
- :class:`GVF`, :class:`Horde`: questions about signals and many of them learned together.
- :func:`realised_return`, :func:`mae_last_fraction`: offline returns and the paper's metric.
- :func:`prediction_log`, :func:`write_prediction_log`, :func:`plot_predictions`: logs.

The import name ``agents`` is also used by the unrelated ``openai-agents`` distribution; the
two cannot be installed in one environment.
"""

from agents.gvf import GVF, GammaLike, Horde
from agents.logs import (
    LOG_COLUMNS,
    plot_predictions,
    prediction_log,
    read_prediction_log,
    write_prediction_log,
)
from agents.returns import complete_returns, mae_last_fraction, realised_return, signal_range
from agents.td import SharedTraceTD, TrueOnlineTD

__all__ = [
    "GVF",
    "LOG_COLUMNS",
    "GammaLike",
    "Horde",
    "SharedTraceTD",
    "TrueOnlineTD",
    "complete_returns",
    "mae_last_fraction",
    "plot_predictions",
    "prediction_log",
    "read_prediction_log",
    "realised_return",
    "signal_range",
    "write_prediction_log",
]
