"""Pictures and pages from the numbers: the figures stage (drawn from stats.json), the HTML and PDF report, and
the generated blocks of the docs."""
