"""A claim's numbers from its runs: aggregation into stats.json, the verdict, the design's false-verdict rates,
power, sequential looks, the pre-registration record and the runs as a table. No figures: those are the
report's (harness/report/figures/)."""
