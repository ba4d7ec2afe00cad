"""`python -m harness`: the command line (harness/cli.py)."""

from harness.cli import main

raise SystemExit(main())
