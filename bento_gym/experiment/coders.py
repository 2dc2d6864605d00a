"""The registry of representations: everything the experiment layer and the bench know of a coder.

Each :class:`Representation` declares, in one place, its config table and sweep keys, how its
table expands into runs, how to build the coder from input bounds, its run id, its relative
cost, its memory beyond the learner, and the form its features come out in. Grid, tasks,
figures and bench look entries up in :data:`REPRESENTATIONS` and never test a representation's
name. Adding a representation is one :func:`register` call here (plus its tests).

Coders built here satisfy :class:`representations.Coder`: ``features_batch(X)`` always returns
``(indices, values_or_None)``, the learner's two arguments.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bento_gym.experiment.checks import Bad, boolean, choice, ints, list_of, real, spec
from representations import Coder, KanervaCoder, SelectiveKanervaCoder, TileCoder
from representations.config import TABLE_LOAD

__all__ = [
    "OUTPUTS",
    "REPRESENTATIONS",
    "SUGGESTED_FRACTION",
    "KanervaConfig",
    "Representation",
    "SelectiveKanervaConfig",
    "TileCodingConfig",
    "ball_fraction",
    "degenerate",
    "features_touched",
    "mean_active",
    "param_columns",
    "register",
    "suggest_radius",
    "tables",
    "tc_tiles",
]

Params = Mapping[str, Any]

TC_OFFSETS: tuple[str, ...] = ("asymmetric", "knight", "uniform")
"""Tiling displacements a ``[tile_coding]`` table may sweep."""

OUTPUTS: tuple[str, ...] = ("indices", "indices+values", "ragged")
"""Forms of ``features_batch``'s indices: (T, n) with no values, (T, n) with (T, n) values, or
the ragged ``(indices_flat, offsets)`` of a coder whose active count varies."""


@dataclass(frozen=True)
class Representation:
    """One representation, as the experiment layer and the bench see it."""

    name: str
    """Value of the ``representation`` column and the first part of its run ids."""
    label: str
    """Name in figures and tables."""
    table: str
    """The TOML table whose sweep produces its runs."""
    config: type
    """Frozen dataclass of that table (fields carry their checks, see :mod:`.checks`)."""
    params: dict[str, type]
    """Its parameters, each a column of the results, with the column's type (int, float or
    str)."""
    expand: Callable[[Any], Iterator[dict[str, Any]]]
    """The table's config -> the parameters of each of its runs."""
    build: Callable[[np.ndarray, np.ndarray, Params], Coder]
    """``(low, high, params) -> coder``."""
    run_id: Callable[[Params], str]
    """The parameters' part of a run id (file-name safe; floats by :func:`repr`, exact, so that
    distinct parameters give distinct ids)."""
    cost: Callable[[Params, int], float]
    """Rough relative cost of a run at a dimension (to start expensive runs first)."""
    output: str
    """One of :data:`OUTPUTS`."""
    features: Callable[[Params, int], int]
    """``(params, dims) -> n_features`` of the coder, without building it (memory estimates)."""
    active: Callable[[Params, int], float]
    """``(params, dims) ->`` expected active features per step (memory estimates)."""
    bytes_per_feature: Callable[[int], int] = field(default=lambda dims: 0)
    """Memory the coder holds per feature at a dimension, beyond the learner's."""
    for_size: Callable[[int, int, int, Params], dict[str, Any]] | None = None
    """``(dims, n_features, seed, options) -> params`` for the bench's sweeps over feature
    counts, if it takes part in them; ``options`` holds the bench's ``tilings`` and ``eta``."""
    check: Callable[[Any], None] | None = None
    """Checks across the table's keys (raises :class:`~.checks.Bad`)."""
    annotate: Callable[[Params], str] | None = None
    """A short label of a configuration written beside its Fig. 4 point (where several
    configurations share a feature count, e.g. tile coding's tiles x tilings), if any."""
    suggest: Callable[[Any, np.ndarray], str] | None = None
    """``(coder, observations) ->`` a fix for a coder that activates no feature, if it has one."""
    kernels: tuple[Any, ...] = ()
    """The numba kernels its coder calls (the coder class's ``kernels``): representations with
    the same kernels compile them once, and an on-disk cache holding them all is warm."""


REPRESENTATIONS: dict[str, Representation] = {}
"""Every registered representation, by name, in registration order."""


def register(entry: Representation) -> Representation:
    """Add a representation to :data:`REPRESENTATIONS`.

    Raises:
        ValueError: The name is taken, the output form is unknown, the table is another
            entry's with a different config class, or a parameter has another entry's name
            with a different type.
    """
    if entry.name in REPRESENTATIONS:
        raise ValueError(f"representation {entry.name!r} is already registered")
    if entry.output not in OUTPUTS:
        raise ValueError(f"output: expected one of {', '.join(OUTPUTS)}, got {entry.output!r}")
    for other in REPRESENTATIONS.values():
        if other.table == entry.table and other.config is not entry.config:
            raise ValueError(f"[{entry.table}]: already the table of {other.name!r}")
        for name, kind in entry.params.items():
            if other.params.get(name, kind) is not kind:
                raise ValueError(
                    f"parameter {name!r} is a {other.params[name].__name__} in "
                    f"{other.name!r}, not a {kind.__name__}"
                )
    REPRESENTATIONS[entry.name] = entry
    return entry


def mean_active(entry: Representation, indices: Any) -> float:
    """Mean number of active features per step of a ``features_batch`` result."""
    if entry.output == "ragged":
        return float(np.diff(indices[1]).mean())
    return float(np.shape(indices)[1])


def features_touched(entry: Representation, indices: Any) -> int:
    """Distinct features active at least once in a ``features_batch`` result."""
    flat = np.ravel(indices[0] if entry.output == "ragged" else indices)
    return int(np.count_nonzero(np.bincount(flat))) if flat.size else 0


def degenerate(entry: Representation, coder: Any, x: np.ndarray, active: float) -> str:
    """Why a run cannot learn anything (``""`` if it can): no feature is ever active.

    Args:
        entry: The run's representation.
        coder: Its coder.
        x: The observations it encoded.
        active: Mean active features per step.
    """
    if active > 0:
        return ""
    hint = f"; try {entry.suggest(coder, x)}" if entry.suggest is not None else ""
    return f"no feature is ever active (the prediction stays 0){hint}"


SUGGESTED_FRACTION = 0.025
"""Active fraction a suggested Kanerva radius aims at (the paper's selective Kanerva ratio)."""


def suggest_radius(coder: KanervaCoder, x: np.ndarray, n_obs: int = 20) -> float:
    """Radius that activates :data:`SUGGESTED_FRACTION` of a Kanerva coder's prototypes.

    The median, over the first ``n_obs`` observations, of the distance to the prototype at
    that quantile of their distances (the unit-cube metric of the coder).
    """
    prototypes = coder.prototypes.astype(np.float64)
    per_obs = [
        np.quantile(np.linalg.norm(prototypes - u, axis=1), SUGGESTED_FRACTION)
        for u in coder.scale(x[:n_obs])
    ]
    return float(np.median(per_obs))


def _prototype_bytes(dims: int) -> int:
    return 8 * dims


def ball_fraction(radius: float, dims: int) -> float:
    """Volume of a ``dims``-ball of ``radius``, capped at 1.

    About the fraction of the unit cube's prototypes within ``radius`` of a point (less near
    the cube's faces).
    """
    log_volume = (dims / 2) * math.log(math.pi) + dims * math.log(radius)
    log_volume -= math.lgamma(dims / 2 + 1)
    return math.exp(min(log_volume, 0.0))


# --- tile coding -----------------------------------------------------------------------------


@dataclass(frozen=True)
class TileCodingConfig:
    """Tile coding configurations, the product of the lists (``[tile_coding]``)."""

    tiles: tuple[int, ...] = field(metadata=spec(ints(1)))
    """Tiles per dimension of each tiling."""
    tilings: tuple[int, ...] = field(metadata=spec(ints(1)))
    """Number of offset tilings (the active count)."""
    memory: tuple[int, ...] = field(metadata=spec(ints(1)))
    """Hashing memory sizes (features); a tiling with fewer tiles than this is not hashed."""
    offsets: tuple[str, ...] = field(
        default=("asymmetric",),
        metadata=spec(list_of(choice(TC_OFFSETS), "names from " + ", ".join(TC_OFFSETS))),
    )
    """Tiling displacements (:class:`representations.TileCoder`): ``"asymmetric"`` (tiles3's
    1, 3, 5, ...), ``"knight"`` (the paper's footnote 2: 1, 2, 3, ...) or ``"uniform"``."""


def tc_tiles(n_features: int, dims: int, tilings: int) -> int:
    """Tiles per dimension so that the tilings hold at least ``n_features`` tiles (at least 2).

    Hashing then folds ``tilings * tiles**dims`` tiles into ``n_features``, so every feature
    can be reached and the memory size is the number of features, as in the paper's Table I.
    """
    return max(2, math.ceil((n_features / tilings) ** (1.0 / dims) - 1e-9))


_MAX_TILES = 2**31
"""Most tiles per dimension (the coders' kernels index tiles with C integers)."""


def _check_tc(config: TileCodingConfig) -> None:
    if max(config.tiles) > _MAX_TILES:
        raise Bad(f"tiles: expected ints <= 2**31, got {max(config.tiles)}")


register(
    Representation(
        name="tc",
        label="TC",
        table="tile_coding",
        config=TileCodingConfig,
        params={"tiles": int, "tilings": int, "memory": int, "offsets": str},
        expand=lambda c: (
            {"tiles": t, "tilings": n, "memory": m, "offsets": o}
            for o, t, n, m in itertools.product(c.offsets, c.tiles, c.tilings, c.memory)
        ),
        build=lambda low, high, p: TileCoder(
            low,
            high,
            tiles=p["tiles"],
            tilings=p["tilings"],
            memory=p["memory"],
            offsets=p.get("offsets", "asymmetric"),
        ),
        run_id=lambda p: (
            f"tiles{p['tiles']}__tilings{p['tilings']}__mem{p['memory']}"
            + ("" if p.get("offsets", "asymmetric") == "asymmetric" else f"__{p['offsets']}")
        ),
        cost=lambda p, dims: float(p["tilings"] * dims * 10),
        output="indices",
        annotate=lambda p: f"{int(p['tiles'])}x{int(p['tilings'])}",
        features=lambda p, dims: p["memory"],
        active=lambda p, dims: p["tilings"],
        bytes_per_feature=lambda dims: 16 * 2 * TABLE_LOAD,
        for_size=lambda dims, n, seed, options: {
            "tiles": tc_tiles(n, dims, options["tilings"]),
            "tilings": options["tilings"],
            "memory": n,
            "offsets": "asymmetric",
        },
        check=_check_tc,
        kernels=TileCoder.kernels,
    )
)

# --- selective Kanerva coding, binary and real-valued ----------------------------------------


@dataclass(frozen=True)
class SelectiveKanervaConfig:
    """Selective Kanerva coding configurations (``[selective_kanerva]``)."""

    prototypes: tuple[int, ...] = field(metadata=spec(ints(1)))
    """Numbers of prototypes K (= features)."""
    eta: tuple[float, ...] = field(
        default=(0.025,),
        metadata=spec(list_of(real(0.0, 1.0, True, True), "numbers in (0, 1)")),
    )
    """Activation ratios: the floor(K * eta) nearest prototypes are active."""
    seeds: tuple[int, ...] = field(default=(0,), metadata=spec(ints(0)))
    """Prototype seeds."""
    real_valued: tuple[bool, ...] = field(
        default=(False,), metadata=spec(list_of(boolean, "booleans"))
    )
    """Binary features, or real-valued ones linear in rank (1 for the nearest, 1/c the c-th)."""


def _check_skc(config: SelectiveKanervaConfig) -> None:
    k, eta = min(config.prototypes), min(config.eta)
    if math.floor(k * eta) < 1:
        raise Bad(
            f"eta: floor(prototypes * eta) must be >= 1 for every pair, "
            f"got prototypes={k}, eta={eta:g}"
        )


def _skc(name: str, label: str, real_valued: bool) -> Representation:
    return Representation(
        name=name,
        label=label,
        table="selective_kanerva",
        config=SelectiveKanervaConfig,
        params={"prototypes": int, "eta": float, "seed": int},
        expand=lambda c: (
            {"prototypes": k, "eta": eta, "seed": seed}
            for real, k, eta, seed in itertools.product(c.real_valued, c.prototypes, c.eta, c.seeds)
            if real is real_valued
        ),
        build=lambda low, high, p: SelectiveKanervaCoder(
            low, high, p["prototypes"], p["eta"], p["seed"], real_valued=real_valued
        ),
        run_id=lambda p: f"K{p['prototypes']}__eta{p['eta']!r}__seed{p['seed']}",
        cost=lambda p, dims: float(p["prototypes"] * (dims + 2)),
        output="indices+values" if real_valued else "indices",
        features=lambda p, dims: p["prototypes"],
        active=lambda p, dims: math.floor(p["prototypes"] * p["eta"]),
        bytes_per_feature=_prototype_bytes,
        for_size=lambda dims, n, seed, options: {
            "prototypes": n,
            "eta": options["eta"],
            "seed": seed,
        },
        check=_check_skc,
        kernels=SelectiveKanervaCoder.kernels_for(real_valued),
    )


register(_skc("skc", "SKC", real_valued=False))
register(_skc("skc_real", "real-valued SKC", real_valued=True))

# --- Kanerva coding ---------------------------------------------------------------------------


@dataclass(frozen=True)
class KanervaConfig:
    """Kanerva coding configurations (``[kanerva]``)."""

    prototypes: tuple[int, ...] = field(metadata=spec(ints(1)))
    """Numbers of prototypes K (= features)."""
    radius: tuple[float, ...] = field(
        metadata=spec(list_of(real(0.0, math.inf, lo_open=True), "numbers > 0"))
    )
    """Activation radii in the unit cube's Euclidean metric."""
    seeds: tuple[int, ...] = field(default=(0,), metadata=spec(ints(0)))
    """Prototype seeds."""


register(
    Representation(
        name="kanerva",
        label="Kanerva",
        table="kanerva",
        config=KanervaConfig,
        params={"prototypes": int, "radius": float, "seed": int},
        expand=lambda c: (
            {"prototypes": k, "radius": r, "seed": seed}
            for k, r, seed in itertools.product(c.prototypes, c.radius, c.seeds)
        ),
        build=lambda low, high, p: KanervaCoder(low, high, p["prototypes"], p["radius"], p["seed"]),
        run_id=lambda p: f"K{p['prototypes']}__r{p['radius']!r}__seed{p['seed']}",
        cost=lambda p, dims: float(p["prototypes"] * (dims + 2)),
        output="ragged",
        features=lambda p, dims: p["prototypes"],
        active=lambda p, dims: p["prototypes"] * ball_fraction(p["radius"], dims),
        bytes_per_feature=_prototype_bytes,
        suggest=lambda coder, x: (
            f"radius {suggest_radius(coder, x):.3g} (activates about "
            f"{SUGGESTED_FRACTION:.1%} of the prototypes on the first observations)"
        ),
        kernels=KanervaCoder.kernels,
    )
)

# --- derived views ----------------------------------------------------------------------------


def tables() -> dict[str, type]:
    """Config table name -> its dataclass, over every registered representation."""
    return {entry.table: entry.config for entry in REPRESENTATIONS.values()}


def param_columns() -> dict[str, type]:
    """Every parameter column of the results, with its type.

    ``seed`` comes first (0 for coders without random parts); the others are null where a
    representation does not have them.
    """
    columns: dict[str, type] = {"seed": int}
    for entry in REPRESENTATIONS.values():
        columns.update(entry.params)
    return columns
