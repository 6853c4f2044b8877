"""Worlds the demonstrations never saw: seeded families of
:class:`~uavirl_edu.sim.config.SimConfig`.

Section 4.6 tests what the paper calls unseen states with one gust into one cell of the
paper's world. Abbeel and Ng's case for a reward is about new *environments*: each family
here changes one thing about the paper's world (section 4.1, Table 2) and keeps the rest.

``"ue_layouts"``
    the paper's 5x5 grid, source 0 and destination 24, the same 75 UEs placed at random
    (``ue_layout="random"``) instead of the authors' positions.
``"endpoints"``
    the paper's grid and UEs, another source and destination: at least
    :data:`MIN_ENDPOINT_HOPS` moves apart, never the paper's pair.
``"grid_7x7"``, ``"grid_10x10"``
    larger grids with the paper's density of UEs (:data:`UES_PER_CELL` per cell, placed at
    random), from one corner to the other.

Every world's hop limit is its fewest-move distance from source to destination plus
:data:`HOP_SLACK` (the paper's: 6 moves from cell 0 to cell 24, hop limit 8). World ``i`` of
``unseen_worlds(family, n, seed)`` depends on ``(family, seed, i)`` only, so a longer list
starts with the shorter one; every world is a ``SimConfig``, validated as any other.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .._internal.checks import is_integer
from .config import SimConfig
from .world import HexGrid

__all__ = ["FAMILIES", "UES_PER_CELL", "HOP_SLACK", "MIN_ENDPOINT_HOPS", "unseen_worlds",
           "endpoint_hops"]

_PAPER = SimConfig()
MIN_ENDPOINT_HOPS = 3
"""The fewest moves between the source and the destination of an ``"endpoints"`` world."""
_SEED_BOUND = 2**31


def endpoint_hops(config: SimConfig) -> int:
    """The fewest moves from ``config``'s source to its destination."""
    grid = HexGrid(config.n_rows, config.n_cols, config.cell_radius_m)
    return int(grid.hop_distances(config.destination_cell)[config.source_cell])


UES_PER_CELL = _PAPER.n_ues // _PAPER.n_cells
"""The paper's density of ground users: 75 UEs over 25 cells (Table 2), 3 per cell."""
HOP_SLACK = _PAPER.hop_limit - endpoint_hops(_PAPER)
"""Moves allowed beyond the fewest from source to destination: the paper's 8 - 6 = 2."""


def _with_hop_limit(config: SimConfig) -> SimConfig:
    return config.replace(hop_limit=endpoint_hops(config) + HOP_SLACK)


def _ue_layout(rng: np.random.Generator) -> SimConfig:
    return _PAPER.replace(ue_layout="random", ue_seed=int(rng.integers(_SEED_BOUND)))


def _endpoints(rng: np.random.Generator) -> SimConfig:
    grid = HexGrid(_PAPER.n_rows, _PAPER.n_cols, _PAPER.cell_radius_m)
    paper_pair = (_PAPER.source_cell, _PAPER.destination_cell)
    while True:
        source, destination = (int(c) for c in rng.choice(_PAPER.n_cells, 2, replace=False))
        hops = int(grid.hop_distances(destination)[source])
        if hops >= MIN_ENDPOINT_HOPS and (source, destination) != paper_pair:
            return _PAPER.replace(source_cell=source, destination_cell=destination,
                                  hop_limit=hops + HOP_SLACK)


def _grid(size: int) -> Callable[[np.random.Generator], SimConfig]:
    def make(rng: np.random.Generator) -> SimConfig:
        n_cells = size * size
        return _with_hop_limit(_PAPER.replace(
            n_rows=size, n_cols=size, n_ues=UES_PER_CELL * n_cells, ue_layout="random",
            ue_seed=int(rng.integers(_SEED_BOUND)), source_cell=0,
            destination_cell=n_cells - 1))
    return make


_MAKERS: dict[str, Callable[[np.random.Generator], SimConfig]] = {
    "ue_layouts": _ue_layout, "endpoints": _endpoints, "grid_7x7": _grid(7),
    "grid_10x10": _grid(10)}
FAMILIES = tuple(_MAKERS)
"""The families of unseen worlds (see the module's docstring)."""


def unseen_worlds(family: str, n_worlds: int, seed: int = 0) -> list[SimConfig]:
    """``n_worlds`` worlds of ``family`` (one of :data:`FAMILIES`), world ``i`` drawn from
    the seed ``(seed, family, i)`` alone."""
    if not (isinstance(family, str) and family in _MAKERS):
        raise ValueError(f"family = {family!r} is invalid: expected one of {list(FAMILIES)}")
    for name, value, low in (("n_worlds", n_worlds, 1), ("seed", seed, 0)):
        if not (is_integer(value) and value >= low):
            raise ValueError(f"{name} = {value!r} is invalid: expected an integer >= {low}")
    index = FAMILIES.index(family)
    return [_MAKERS[family](np.random.default_rng((int(seed), index, i)))
            for i in range(int(n_worlds))]
