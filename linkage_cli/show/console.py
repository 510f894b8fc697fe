"""The consoles the commands print on (rich): stdout's, and stderr's for progress."""

from __future__ import annotations

import os
import sys

from rich.console import Console


def _console() -> Console:
    """stdout's console: as wide as the terminal; to a pipe or file (CI logs, ``| less``),
    ``COLUMNS`` wide when set, else wide enough that no set wraps and no name is cut."""
    if sys.stdout.isatty() or os.environ.get("COLUMNS"):
        return Console(highlight=False, emoji=False)
    return Console(highlight=False, emoji=False, width=UNWRAPPED)


#: the width of output to a pipe or file: tables take only the width they need
UNWRAPPED = 1000

out = _console()
#: stderr's console (the progress of a long solve, on a terminal only)
err_console = Console(stderr=True, highlight=False, emoji=False)
