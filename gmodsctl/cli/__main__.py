"""``python -m gmodsctl.cli``: the same command line."""

from gmodsctl.cli import main

main()
