"""`python -m planarmp ...`: the `planarmp` command."""
from .cli import entry

entry()
