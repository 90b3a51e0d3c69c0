"""How far below its last value a refinement sequence can still go: a geometric tail, or "not converged".

A sequence of upper bounds that each refinement lowers (the polish at K, 2K, 4K segments) is taken to shrink
geometrically: with d the last two decreases and rho = d_last / d_before, the rest of it is d_last rho / (1 - rho),
counted SAFETY times. That needs rho <= RHO_MAX (a clearly shrinking step) or a last step that is negligible;
otherwise the sequence is not converged, and its tail is the whole decrease it has shown or NOT_CONVERGED_RHO's
tail, whichever is larger: never a small number.
"""
from dataclasses import dataclass

RHO_MAX = 0.7           # a step at most this times the one before counts as converging geometrically
NOT_CONVERGED_RHO = 0.9  # the ratio assumed for the tail of a sequence that is not
SAFETY = 2.0            # the geometric tail counted this many times
NEGLIGIBLE = 1e-6       # a last step below this (relative) ends a sequence whatever its ratio


@dataclass(frozen=True)
class Tail:
    """The estimate below the last value: how far [same unit], the ratio seen (None: too few values), converged."""

    below: float
    ratio: float | None
    converged: bool


def tail(values):
    """The Tail of a sequence of values, each refinement's best so far (at least one value)."""
    values = [float(v) for v in values]
    last = values[-1]
    steps = [a - b for a, b in zip(values[:-1], values[1:])]
    if not steps:
        return Tail(0.0, None, False)
    spread = values[0] - last
    if abs(steps[-1]) <= NEGLIGIBLE * abs(last) and (len(steps) == 1 or abs(steps[-2]) <= 10 * NEGLIGIBLE * abs(last)):
        return Tail(max(steps[-1], 0.0), None, True)
    if len(steps) < 2 or steps[-2] <= 0:
        return Tail(max(spread, steps[-1] * NOT_CONVERGED_RHO / (1 - NOT_CONVERGED_RHO)), None, False)
    ratio = steps[-1] / steps[-2]
    if 0.0 <= ratio <= RHO_MAX:
        return Tail(SAFETY * steps[-1] * ratio / (1.0 - ratio), ratio, True)
    return Tail(max(spread, max(steps[-1], 0.0) * NOT_CONVERGED_RHO / (1 - NOT_CONVERGED_RHO)), ratio, False)
