"""`python -m agents ...` entry point."""

from agents.cli import main

raise SystemExit(main())
