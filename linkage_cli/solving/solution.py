"""What a solve answers: each joint's set (``JointResult``) and the whole ``Solution``."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..geometry.arcs import ArcSet, IntervalSet
from ..geometry.grashof import FourBar
from ..mechanism.model import Joint, Mechanism


@dataclass(frozen=True)
class JointResult:
    joint: Joint
    feasible: ArcSet | IntervalSet
    #: the set is exact; false: an outer enclosure (nothing reachable left out), unless
    #: ``tested``
    exact: bool = True
    #: found by tests that can miss a narrow piece (``Solution.tested`` says which):
    #: neither exact nor an enclosure; only its verified configurations are proved
    tested: bool = False


@dataclass(frozen=True)
class Solution:
    mechanism: Mechanism
    assembles: bool
    mobility: int | None
    joints: tuple[JointResult, ...]
    witness: dict[str, float] | None
    residual: float | None
    precision: float
    seconds: float
    fixed: dict[str, float]
    #: when a --fix value is why it does not assemble: (joint, its unfixed feasible set),
    #: or ("", None) when only the combination of fixed values is impossible
    blocked_by: tuple[str, ArcSet | None] | None = None
    #: the planar four-bar loops, with their Grashof type
    four_bars: tuple[FourBar, ...] = ()
    #: angles the solver introduced (triangulated spatial loops): name -> set
    auxiliary: tuple[tuple[str, ArcSet], ...] = ()
    #: verified rigid configurations (mobility 0) found inside a family (``conformations``)
    isolated: tuple[dict[str, float], ...] = ()
    #: the equations share variables in a cycle: the sets are enclosures found by splitting
    cyclic: bool = False
    #: of an enclosure (``cyclic``): per variable, per arc of its set, the lowest and
    #: highest values verified configurations reach in it, or None (``reach``)
    reached: dict[str, list[tuple[float, float] | None]] = field(default_factory=dict)
    #: the verified configurations (joints and auxiliary angles) at those values
    reached_at: dict[str, list[tuple[dict[str, float], dict[str, float]] | None]] = field(
        default_factory=dict)
    #: how far the fixed values were widened to close (``solve``: rounding at a flat
    #: configuration), or 0
    fix_widened_by: float = 0.0
    #: why neither a witness nor a proof of impossibility was found (exit 3), or ""; the
    #: sets are then outer enclosures (nothing feasible left out), not a proof of anything
    undecided: str = ""
    #: what the ``tested`` sets come from, and why that is no proof (general loops), or ""
    tested: str = ""
    #: a chain's sets that fragmented (``graph.propagate(merged=...)``): per variable, how
    #: many gaps were bridged; every set is then an outer enclosure (``exact`` false)
    merged: dict[str, int] = field(default_factory=dict)
    #: why the sets not exact are outer enclosures, where the reason is neither a cycle's
    #: refinement (``cyclic``) nor a chain's merging (``merged``): one loop with too many
    #: limited joints for its strata (``many_limits``: ``reached`` gives the verified
    #: inner ends per arc), a rigid cut with too many branches (``many_branches``); or ""
    enclosed: str = ""
    #: per variable whose set is an enclosure, values proved reachable (each extends to a
    #: configuration within every limit): a bracket's inner set (``many_limits``)
    reachable: dict[str, ArcSet] = field(default_factory=dict)
