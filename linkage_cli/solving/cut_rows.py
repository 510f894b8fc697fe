"""Boxes on intervals of a rigid cut: *rows*, and their unions over thin blocks.

Over a block of the cut x, the formulas of ``rigid_cut.step_configurations`` on
intervals (``intervals``) give, for each choice of configuration per equation, a box
holding every configuration with x in the block: a *row* (``rows``).  A row whose
triangle cannot close, or whose variable misses its domain, is dropped.
``propagate_pieces``: the union of the rows over thin blocks, split further at the
unions' ends, is an outer enclosure like the union of exact propagations over wider
blocks (``cycles.union_over_blocks``), and tighter: a row follows its curve, where a
block's propagation holds the box of every variable's range over the block.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from ..geometry.arcs import ATOL, TAU, ArcSet
from . import intervals as iv
from .intervals import Pair
from .rigid_cut import Step


def _through(step: Step, values: dict[str, Pair], origin: np.ndarray,
             domains: Mapping[str, ArcSet]) -> tuple[dict[str, Pair], np.ndarray]:
    """The rows after one step: each row's inputs pinned, then its triangle in both
    configurations (twice the rows), those that close and meet the domains kept."""
    rows = len(origin)
    if not rows:
        return values, origin
    # constants stay floats until a pinning mixes them with the rows' arrays
    vertices = [[v.terms[0][0], v.terms[0][1], (v.const, v.const)] for v in step.equation.vertices]
    sides = [iv.Side.of_angles((s, s)) for s in step.equation.sides]
    for q in step.inputs:
        k = next(i for i, v in enumerate(vertices) if v[0] == q)
        _, sign, const = vertices[k]
        value = values[q] if sign > 0 else (-values[q][1], -values[q][0])
        before, after = (k - 1) % len(vertices), (k + 1) % len(vertices)
        p, u, w = iv.pin(sides[before], sides[k], iv.add(const, value))
        vertices[before][2] = iv.add(vertices[before][2], u)
        vertices[after][2] = iv.add(vertices[after][2], w)
        sides[before] = p
        del vertices[k], sides[k]
    angles, closes = (iv.triangle(sides, rows) if len(sides) == 3 else
                      iv.two_gon([tuple(iv.each_row(v, rows) for v in s.angles()) for s in sides]))
    copies = len(angles[0][0]) // rows
    keep = closes
    found = {}
    for (name, sign, const), angle in zip(vertices, angles):
        q = iv.sub(angle, tuple(c if isinstance(c, float) else np.concatenate([c] * copies)
                              for c in const))
        if sign < 0:
            q = (-q[1], -q[0])
        found[name], meets = iv.clip(q, domains[name])
        keep &= meets
    kept = np.flatnonzero(keep)
    source = kept % rows  # the row each kept one was copied from
    out = {q: (lo[source], hi[source]) for q, (lo, hi) in values.items()}
    out.update({q: (lo[kept], hi[kept]) for q, (lo, hi) in found.items()})
    return out, origin[source]


def rows(steps: Sequence[Step], cut: str, blocks: Pair, domains: Mapping[str, ArcSet],
         thin: float = 0.0) -> tuple[dict[str, Pair], np.ndarray]:
    """Every row over the blocks of the cut (``(lo, hi)`` arrays): per variable its
    intervals, and the index of each row's block.  A block narrower than ``thin`` is
    evaluated widened by it on both sides, as ``graph._narrow`` widens domains thinner
    than ``graph.TINY``: at isolated solutions the closed forms are known only to about
    sqrt(eps), and a row over a thinner block is more precise than the model (Fig. 8's
    isolated fixed points were lost in blocks of 1e-12).  A row's cut is still its
    block: the blocks cover the cut."""
    lo, hi = blocks
    pad = np.where(hi - lo < thin, thin, 0.0)
    values = {cut: (lo - pad, hi + pad)}
    origin = np.arange(len(lo))
    for step in steps:
        values, origin = _through(step, values, origin, domains)
    values[cut] = (lo[origin], hi[origin])
    return values, origin


def distinct(indices: np.ndarray) -> np.ndarray:
    """The distinct non-negative integers, ascending (``np.unique`` would import
    ``numpy.ma``: 17 ms in a fresh process)."""
    return np.flatnonzero(np.bincount(indices))


def union_arcs(lo: np.ndarray, hi: np.ndarray) -> ArcSet:
    """The union of circular intervals as an arc set (merged in numpy first)."""
    if not len(lo):
        return ArcSet.empty()
    return ArcSet(_unions_by_piece(lo, hi, np.zeros(len(lo), dtype=int))[0])


#: rounds in which the blocks of the rows at an end of a union are split (``_split_at_ends``)
SPLIT_ROUNDS = 3
#: parts such a block is split into
SPLIT = 8


def blocks(lo: np.ndarray, hi: np.ndarray, parts: int) -> Pair:
    """Each block [lo, hi] cut into ``parts`` equal blocks, in order."""
    fractions = np.linspace(0.0, 1.0, parts + 1)
    width = (hi - lo)[:, None]
    return ((lo[:, None] + width * fractions[:-1]).ravel(),
            (lo[:, None] + width * fractions[1:]).ravel())


def _at_ends(values: dict[str, Pair], cut: str, limits: Mapping[str, ArcSet],
             before: list[ArcSet] | None) -> tuple[np.ndarray, list[ArcSet]]:
    """Indices of the rows to split: per end of each variable's union (but the cut's, and
    ends of its limit, where thinner blocks cannot help), the ENDS_SPLIT widest rows in
    that variable that reach it (many rows can share an end that a domain's end sets
    elsewhere in the chain: splitting them all would multiply them for nothing); and
    the unions.  ``before``: the unions of the round before, whose arcs the rows now
    narrow (``_narrowed``), or None to merge the rows afresh."""
    names = [q for q in values if q != cut]
    unions = (_unions_of_each(values, names) if before is None else
              [_narrowed(values[q], union) for q, union in zip(names, before)])
    chosen: list[np.ndarray] = []
    for q, union in zip(names, unions):
        if union.is_full() or union.is_empty():
            continue
        lo, hi = values[q]
        limit = limits[q]
        for v, ends in ((lo, [a for a, _ in union]), (hi, [b for _, b in union])):
            placed = np.remainder(v, TAU)  # once per side: the ends' tests are differences
            for e in ends:
                if not limit.is_full() and any(abs(math.remainder(e - f, TAU)) <= ATOL
                                               for f in limit.endpoints()):
                    continue
                apart = np.abs(placed - e % TAU)  # within ATOL on the circle: either way
                at = np.flatnonzero((apart <= ATOL) | (apart >= TAU - ATOL))
                chosen.append(at[np.argsort(lo[at] - hi[at])][:ENDS_SPLIT])
    return np.concatenate(chosen) if chosen else np.array([], dtype=int), unions


def _narrowed(rows_of_q: Pair, union: ArcSet) -> ArcSet:
    """Each arc of a union of rows narrowed to the hull of the rows now inside it, once
    some rows were replaced by those of parts of their blocks (which lie inside theirs):
    the new union's ends, but for a gap that would open inside an arc (not looked for:
    this only chooses rows to split)."""
    if union.is_full() or union.is_empty():
        return union
    lo, hi = rows_of_q
    arcs = []
    for a, b in union:
        placed = a + np.remainder(lo - a + ATOL, TAU) - ATOL
        inside = placed <= b + ATOL
        if inside.any():
            arcs.append((float(placed[inside].min()), float((placed + (hi - lo))[inside].max())))
    return ArcSet(arcs)


def _unions_of_each(values: dict[str, Pair], names: Sequence[str]) -> list[ArcSet]:
    """``union_arcs`` of each named variable's rows, all in one ``_unions_by_piece``."""
    if not names or not len(values[names[0]][0]):
        return [ArcSet.empty() for _ in names]
    rows = len(values[names[0]][0])
    merged = _unions_by_piece(np.concatenate([values[q][0] for q in names]),
                              np.concatenate([values[q][1] for q in names]),
                              np.repeat(np.arange(len(names)), rows))
    return [ArcSet(merged[k]) for k in range(len(names))]


#: rows split per end of a union in a round (``_at_ends``)
ENDS_SPLIT = 2


def _split_at_ends(steps: Sequence[Step], cut: str, lo: np.ndarray, hi: np.ndarray,
                   limits: Mapping[str, ArcSet], thin: float) -> tuple[dict[str, Pair], np.ndarray]:
    """The rows over the blocks [lo, hi] and the index of each row's block, where the
    blocks of the rows that reach an end of a variable's union are replaced, SPLIT_ROUNDS
    times, by the rows of their SPLIT parts (branch and bound on the ends: a row
    overestimates by about its block's width, much more at a fold, where an angle goes
    as the square root of the cosine, and a row that a limit cuts keeps its other
    variables' whole intervals).  ``thin``: see ``rows``."""
    leaf_lo, leaf_hi, leaf_block = lo, hi, np.arange(len(lo))
    values, origin = rows(steps, cut, (lo, hi), limits, thin)
    unions = None
    for _ in range(SPLIT_ROUNDS):
        if not len(origin):
            break
        at, unions = _at_ends(values, cut, limits, unions)
        split = distinct(origin[at])
        if not len(split):
            break
        stay = ~np.isin(origin, split)
        sub_lo, sub_hi = blocks(leaf_lo[split], leaf_hi[split], SPLIT)
        first = len(leaf_lo)
        leaf_lo, leaf_hi = np.concatenate([leaf_lo, sub_lo]), np.concatenate([leaf_hi, sub_hi])
        leaf_block = np.concatenate([leaf_block, np.repeat(leaf_block[split], SPLIT)])
        more, more_origin = rows(steps, cut, (sub_lo, sub_hi), limits, thin)
        values = {q: (np.concatenate([v[0][stay], more[q][0]]),
                      np.concatenate([v[1][stay], more[q][1]])) for q, v in values.items()}
        origin = np.concatenate([origin[stay], more_origin + first])
    return values, leaf_block[origin]


def propagate_pieces(steps: Sequence[Step], cut: str, domains: Mapping[str, ArcSet],
                     pieces: Sequence[ArcSet], blocks_per_piece: int,
                     limits: Mapping[str, ArcSet], thin: float) -> PieceRows:
    """The rows of each piece of the cut (one arc each) over ``blocks_per_piece`` blocks
    (split further where they reach an end, ``_split_at_ends``), each variable's
    intervals cut by ``limits``: per piece, the union of its rows (``PieceRows.at``),
    what ``cycles._propagate_blocks`` gives, from thinner blocks (but not thinner than
    ``thin``, see ``rows``); and every variable's union over all pieces at once
    (``PieceRows.union``)."""
    ends = np.array([piece.arcs[0] for piece in pieces])
    lo, hi = blocks(ends[:, 0], ends[:, 1], blocks_per_piece)
    values, origin = _split_at_ends(steps, cut, lo, hi, limits, thin)
    return PieceRows(cut, list(pieces), domains, values, origin // blocks_per_piece)


class PieceRows:
    """The rows of ``propagate_pieces`` and the piece of each.  ``union`` merges each
    variable's rows over all pieces in one sort; a piece's domains (``at``) are merged
    only when asked for (``cycles.excluded`` revisits a few)."""

    def __init__(self, cut: str, pieces: list[ArcSet], domains: Mapping[str, ArcSet],
                 values: dict[str, Pair], piece_of: np.ndarray):
        self.cut, self.pieces, self.domains = cut, pieces, domains
        self.names = [q for q in values if q != cut]
        self.values, self.piece_of = values, piece_of
        self.held = np.bincount(piece_of, minlength=len(pieces)) > 0
        self._at: dict[int, _PieceDomains] = {}

    def union(self) -> dict[str, ArcSet]:
        """Each variable's union over the pieces that hold rows (the cut's: those pieces
        cut by its domain, as the scan decided it), the others' domains as given."""
        merged = _unions_of_each(self.values, self.names)
        held = [piece for piece, kept in zip(self.pieces, self.held.tolist()) if kept]
        cut_arcs = [arc for piece in held for arc in piece.arcs]
        return {**self.domains, **dict(zip(self.names, merged)),
                self.cut: ArcSet(cut_arcs) & self.domains[self.cut]}

    def at(self, k: int) -> Mapping[str, ArcSet] | None:
        """Piece k's domains (each variable's rows in it merged when first read), or None
        where no row is left."""
        if not self.held[k]:
            return None
        return self._at.setdefault(k, _PieceDomains(self, k))


class _PieceDomains(Mapping):
    """One piece's domains from ``PieceRows``: the cut's is the piece cut by its domain,
    a variable's with rows is their union (``union_arcs``), the others' as given."""

    def __init__(self, rows: PieceRows, k: int):
        self._rows, self._k = rows, k
        self._found: dict[str, ArcSet] = {}

    def __getitem__(self, q: str) -> ArcSet:
        rows = self._rows
        if q not in self._found:
            if q == rows.cut:
                self._found[q] = rows.pieces[self._k] & rows.domains[q]
            elif q in rows.values:
                mine = rows.piece_of == self._k
                lo, hi = rows.values[q]
                self._found[q] = union_arcs(lo[mine], hi[mine])
            else:
                self._found[q] = rows.domains[q]
        return self._found[q]

    def __iter__(self):
        return iter(self._rows.domains)

    def __len__(self) -> int:
        return len(self._rows.domains)


def _unions_by_piece(lo: np.ndarray, hi: np.ndarray, piece: np.ndarray
                     ) -> dict[int, list[tuple[float, float]]]:
    """``union_arcs`` of the rows of each piece, all pieces in one pass: rows sorted by
    piece, then by start (one key: each piece's starts raised by GROUP times its index;
    starts below 2*pi), and a running maximum of the ends that cannot carry from one
    piece into the next (the ends raised alike: below 4*pi).  The rounding of the
    shift and back, two spacings of the largest shifted end, is given back outwards
    with 1e-13 more; an arc starts at the least start of its rows (rounding may swap
    two rows whose starts differ by less than a spacing)."""
    if not len(lo):
        return {}
    start = np.remainder(lo, TAU)
    stop = start + np.minimum(hi - lo, TAU)
    shift = GROUP * piece
    order = np.argsort(start + shift)
    piece, start, stop, shift = piece[order], start[order], stop[order], shift[order]
    slack = 1e-13 + 2.0 * float(np.spacing(GROUP * (float(piece.max()) + 1.0)))
    reach = np.maximum(np.maximum.accumulate(stop + shift) - shift + slack, stop)
    new = np.ones(len(start), dtype=bool)
    new[1:] = (piece[1:] != piece[:-1]) | (start[1:] > reach[:-1] + ATOL)
    firsts = np.flatnonzero(new)
    lasts = np.concatenate([firsts[1:] - 1, [len(start) - 1]])
    lows = np.minimum.reduceat(start, firsts)
    out: dict[int, list[tuple[float, float]]] = {}
    for k, a, b in zip(piece[firsts].tolist(), lows.tolist(),
                       np.minimum(reach[lasts], lows + TAU).tolist()):
        out.setdefault(k, []).append((a, b))
    return out


#: the shift between pieces in ``_unions_by_piece`` (above the 4*pi an end can reach)
GROUP = 16.0
