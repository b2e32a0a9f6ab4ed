"""`planarmp bench`: compare any planners on any scenarios, one isolated process per trial."""
from .command import add_bench_command

__all__ = ["add_bench_command"]
