"""Numbers rounded to what they mean, and per-terrain values (few terrains) or quartiles (many) for tables."""
import math

import numpy as np

FEW_TERRAINS = 4   # up to this many terrains a table prints every terrain's value instead of quartiles


def sig(value, digits=2):
    """`value` to `digits` significant digits in plain notation (integers keep all their digits): 0.012, 3.4, 1234."""
    if not np.isfinite(value):
        return "–"
    if value == 0:
        return "0"
    decimals = max(0, digits - 1 - math.floor(math.log10(abs(value))))
    return f"{value:.{decimals}f}"


def seconds(value):
    """A mission time or improvement [s]: two decimals (0.01 s is what the solvers' agreement means)."""
    return f"{value:.2f}" if np.isfinite(value) else "–"


def count(value):
    """An evaluation count with thousands separators."""
    return f"{value:,.0f}" if np.isfinite(value) else "–"


def percent(value):
    """A relative value given as a fraction, in percent with two decimals."""
    return f"{value * 100:.2f}" if np.isfinite(value) else "–"


def share(hits, total):
    """'k/n (p %)' of a success or feasibility count."""
    return f"{hits}/{total} ({hits / total * 100:.0f} %)" if total else "–"


def never(fmt):
    """`fmt` that shows an infinite cost (a target never reached) as 'never'."""
    return lambda value: "never" if value == np.inf else fmt(value)


def spread(values, fmt):
    """Per-terrain values (in terrain order, NaN: no value there; inf: a cost never paid) as shown: each one
    ('a / – / c') for up to FEW_TERRAINS terrains, else 'median [q25, q75]' of the known ones; '–' when none is."""
    known = np.asarray([x for x in values if not np.isnan(x)], float)
    if not len(known):
        return "–"
    if len(values) <= FEW_TERRAINS:
        return " / ".join(fmt(x) for x in values)
    # interpolating towards an infinite cost is undefined: take the nearest order statistic then
    method = "linear" if np.isfinite(known).all() else "nearest"
    q25, med, q75 = np.quantile(known, [0.25, 0.5, 0.75], method=method)
    return f"{fmt(med)} [{fmt(q25)}, {fmt(q75)}]"
