"""Statistics that know nothing of claims: bootstrap and t intervals, exact rank and order-statistic intervals,
circular statistics and alpha spending. The bottom layer; it imports no other harness package."""
