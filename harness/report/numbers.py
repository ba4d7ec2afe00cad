"""Numbers as a reader wants them: as many digits as the interval's width justifies, no "-0.00", big and tiny
values in compact scientific notation. No torch."""

from __future__ import annotations

import math

from harness.statistics.intervals import Interval

SIGNIFICANT = 3
"""Digits of a number shown without an interval (or with one of zero width)."""


def _scientific(value: float) -> str:
    mantissa, exponent = f"{value:.{SIGNIFICANT - 1}e}".split("e")
    return f"{mantissa.rstrip('0').rstrip('.')}e{int(exponent)}"


def number(value: float | None, decimals: int | None = None) -> str:
    """`value` with `decimals` places (default: SIGNIFICANT significant digits); 1e6 and above, and without
    `decimals` non-zero values below 1e-3, in scientific notation; a value that rounds to zero is "0"."""
    if value is None:
        return "—"
    if not math.isfinite(value):
        return str(value)
    if value != 0 and (abs(value) >= 1e6 or (decimals is None and abs(value) < 1e-3)):
        return _scientific(value)
    if decimals is None:
        decimals = 0 if value == 0 else max(0, SIGNIFICANT - 1 - math.floor(math.log10(abs(value))))
    text = f"{value:.{decimals}f}"
    return "0" if float(text) == 0 else text


def interval_decimals(low: float, high: float, point: float) -> int | None:
    """Places that show the interval's width to two significant digits (none for a zero-width interval:
    the point's own significant digits then)."""
    width = high - low
    if not (math.isfinite(width) and width > 0):
        return None
    return max(0, 1 - math.floor(math.log10(width)))


MOST_DECIMALS = 6
"""Places at most that a value compared with a threshold is shown with to tell them apart."""


def separating_decimals(value: float, threshold: float, decimals: int) -> int:
    """At least `decimals` places, more where `value` would otherwise print as `threshold` (0.4953 against 0.5 at
    two places): enough to show which side of it the value lies, up to MOST_DECIMALS."""
    if not (math.isfinite(value) and math.isfinite(threshold)) or value == threshold:
        return decimals
    while decimals < MOST_DECIMALS and f"{value:.{decimals}f}" == f"{threshold:.{decimals}f}":
        decimals += 1
    return decimals


def interval(value: Interval, against: dict[str, float] | None = None) -> str:
    """'point [ci_low, ci_high]', all three with the places the interval's width justifies; a field named in
    `against` ({field: threshold}) gets more where it would otherwise print as its threshold (0.4953 against 0.5:
    "0.26 [0.02, 0.495]")."""
    point, low, high = value.point, value.ci_low, value.ci_high
    if max(abs(point), abs(low), abs(high)) >= 1e6:
        return f"{number(point)} [{number(low)}, {number(high)}]"
    decimals = interval_decimals(low, high, point)
    fields = {"point": point, "ci_low": low, "ci_high": high}
    places: dict[str, int | None] = dict.fromkeys(fields, decimals)
    for field, threshold in (against or {}).items():
        base = decimals if decimals is not None else significant_places(fields[field])
        places[field] = separating_decimals(fields[field], threshold, base)
    shown = {field: number(x, places[field]) for field, x in fields.items()}
    return f"{shown['point']} [{shown['ci_low']}, {shown['ci_high']}]"


def significant_places(value: float) -> int:
    return 0 if value == 0 else max(0, SIGNIFICANT - 1 - math.floor(math.log10(abs(value))))
