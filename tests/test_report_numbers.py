"""The report's numbers: digits justified by the interval's width, no negative zero, compact large values."""

from __future__ import annotations

import math

import pytest

from harness.report.numbers import interval, number, separating_decimals
from harness.statistics.intervals import Interval


@pytest.mark.parametrize("value, text", [
    (0.5634, "0.563"), (316.24, "316"), (11.96, "12.0"), (-166.3, "-166"), (0.0, "0"), (-0.0004, "-4e-4"),
    (-0.00001, "-1e-5"), (33138828081965.88, "3.31e13"), (1000.0, "1000"), (None, "—"), (math.nan, "nan"),
])
def test_a_number_gets_three_significant_digits(value, text) -> None:
    assert number(value) == text


@pytest.mark.parametrize("triple, text", [
    ((0.5634, 0.3212, 0.7811), "0.56 [0.32, 0.78]"),  # width 0.46: hundredths
    ((11.96, 11.13, 12.79), "12.0 [11.1, 12.8]"),
    ((-57.8, -74.0, -41.5), "-58 [-74, -42]"),
    ((-0.001, -0.004, 0.003), "-0.0010 [-0.0040, 0.0030]"),  # width 0.007: four places
    ((-0.0001, -0.31, 0.22), "0 [-0.31, 0.22]"),  # no "-0.00"
    ((-0.0001, -0.0002, 0.0001), "-0.00010 [-0.00020, 0.00010]"),
    ((1.0, 1.0, 1.0), "1.00 [1.00, 1.00]"),  # zero width: the point's significant digits
    ((3.3e13, 1.2e12, 5.0e13), "3.3e13 [1.2e12, 5e13]"),
])
def test_an_interval_shows_the_digits_its_width_justifies(triple, text) -> None:
    assert interval(Interval(*triple)) == text


def test_a_value_is_shown_apart_from_the_threshold_it_is_compared_with() -> None:
    assert interval(Interval(0.26, 0.02, 0.4953), {"ci_high": 0.5}) == "0.26 [0.02, 0.495]"
    assert interval(Interval(0.54, 0.29999831, 0.7611), {"ci_low": 0.3}) == "0.54 [0.299998, 0.76]"
    assert interval(Interval(0.26, 0.02, 0.4953)) == "0.26 [0.02, 0.50]"  # without the threshold: width's places
    assert interval(Interval(0.56, 0.32, 0.78), {"ci_low": 0.3}) == "0.56 [0.32, 0.78]"  # already apart
    assert separating_decimals(0.30000001, 0.3, 2) == 6  # as far as MOST_DECIMALS, no further
    assert separating_decimals(0.3, 0.3, 2) == 2  # on the threshold: nothing to separate
