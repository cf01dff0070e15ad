"""The `servopneu` command line (`cli/main.py` builds the parser; one module per command family)."""
