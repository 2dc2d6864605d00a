"""Numerical constants of the learners: lazy-trace renormalisation, flushing and divergence.

The sparse true online TD(lambda) keeps its eligibility trace as ``e = s * e_tilde`` (see
:mod:`agents.td`). These constants bound how far ``s`` may shrink before a new epoch starts,
when a decayed trace entry is dropped, and when a prediction counts as diverged.
"""

from __future__ import annotations

import os

import numba

__all__ = ["CACHE", "DIVERGENCE_FACTOR", "FLUSH_BELOW", "INTERNAL", "RENORM_BELOW"]

CACHE: bool = not numba.config.BOUNDSCHECK and os.environ.get("BENTO_GYM_NO_CACHE") != "1"
"""Cache compiled kernels on disk, except under ``NUMBA_BOUNDSCHECK=1`` (numba's cache ignores
that flag and would load the unchecked machine code) or ``BENTO_GYM_NO_CACHE=1`` (numba's
cache loads pickled index files, so its directory must be trusted; this turns it off)."""

INTERNAL = {"no_cpython_wrapper": True, "no_cfunc_wrapper": True}
"""numba options of a kernel that only other kernels call: numba builds no Python or C wrapper
for it (they cost a fraction of a second each on a cold cache); it cannot be called from
Python."""

RENORM_BELOW: float = 1e-4
"""A new trace epoch starts when the global trace scale ``s`` drops below this.

Entries added at scale ``s`` are stored as ``value / s``, so this bounds the stored
magnitudes (and the cancellation in ``theta_tilde + e_tilde * A``) to ``1 / RENORM_BELOW``
times the true ones. Measured against the dense algorithm over 10^5 steps at the paper's
settings, the largest prediction error is about 2e-12 (3e-10 at 1e-6, 4e-13 at 1e-3); an
epoch ends every ~80 steps there.
"""

FLUSH_BELOW: float = 1e-16
"""A trace entry is set to zero once it has decayed by this factor across epoch boundaries.

Its remaining influence on theta is about one rounding of the dense algorithm's own update.
With ``RENORM_BELOW = 1e-4`` an entry catches up over at most five epochs (bounded work).
"""

DIVERGENCE_FACTOR: float = 1e6
"""A prediction ``v`` diverged if not finite or ``|v| > DIVERGENCE_FACTOR * (1 + max|C|)``."""
