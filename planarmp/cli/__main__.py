"""`python -m planarmp.cli ...`: the `planarmp` command."""
from .main import entry

entry()
