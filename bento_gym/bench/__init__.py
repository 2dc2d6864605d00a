"""Benchmarks behind ``bento-gym bench``: one module per measurement.

Each measurement module exposes ``run(quick: bool = False)`` returning a JSON-serialisable
result (a dict; for :mod:`.table1` the list of Table I rows) and ``report(result) -> str``
(a human-readable table):

- :mod:`.table1`: the paper's Table I by search (max features whose step fits in 100 ms).
- :mod:`.latency`: per-step latency split into encode and learn (median, p99, max).
- :mod:`.coders`: our coders' encode against the peers of :mod:`.peers`.
- :mod:`.learner`: the learner's step time against the number of features.
- :mod:`.simulation`: simulated sorting stream speed as a multiple of real time.
- :mod:`.scaling`: step time against K and against dimensions, and its figure.
- :mod:`.first_run`: the quickstart on a cold numba cache against the same run warm.

:mod:`.workloads` defines the timed online step; :mod:`.suite` runs the chosen sections;
:mod:`.targets` checks a whole result against the project's performance targets. The timing
helpers are :mod:`bento_gym.timing`, shared with the experiment layer.
"""

__all__: list[str] = []
