"""Seeds in stages (a group-sequential design): the confidence of each look, so that the verdict's error across
all looks stays within the rule's.

A budget may run its seeds in stages (`stages: [3, 6, 10]`, seeds per arm at each look) and stop at the first look
whose verdict decides. Each interval bound a rule reads errs at most (1 - confidence) / 2 at one look; across K
looks the error it may spend is shared out by an alpha-spending function of the information fraction
t_k = n_k / n_K (Lan & DeMets 1983; Jennison & Turnbull, *Group Sequential Methods*, 2000, Ch. 7):

- O'Brien-Fleming type: alpha(t) = 2 - 2 Phi(z_{1 - alpha/2} / sqrt(t)) (little at early looks, most at the last);
- Pocock type: alpha(t) = alpha ln(1 + (e - 1) t) (about evenly).

Look k spends alpha(t_k) - alpha(t_{k-1}) and reads intervals at confidence 1 - 2 (alpha(t_k) - alpha(t_{k-1})),
so the chance that a bound errs at any look is at most alpha by the union bound (less, since the looks share
seeds); harness/analysis/design_rates.py simulates the whole sequence to give the rate itself. No numpy.
"""

from __future__ import annotations

import math
from typing import Literal, Sequence

from scipy.stats import norm

Spending = Literal["obrien-fleming", "pocock"]


def spent(t: float, alpha: float, spending: Spending) -> float:
    """The one-sided error spent by information fraction t (0 < t <= 1): alpha(1) = alpha."""
    if spending == "pocock":
        return alpha * math.log(1 + (math.e - 1) * t)
    return float(2 - 2 * norm.cdf(norm.ppf(1 - alpha / 2) / math.sqrt(t)))


def look_confidences(confidence: float, stages: Sequence[int], spending: Spending) -> tuple[float, ...]:
    """The confidence of the intervals read at each look: the one-sided error a bound may spend there, two-sided."""
    alpha = (1 - confidence) / 2
    fractions = [n / stages[-1] for n in stages]
    cumulative = [spent(t, alpha, spending) for t in fractions]
    increments = [cumulative[0]] + [b - a for a, b in zip(cumulative, cumulative[1:])]
    return tuple(1 - 2 * increment for increment in increments)
