"""One-line command-line errors: ``PROG: error: MESSAGE`` on stderr, exit code 2."""

from __future__ import annotations

import argparse
import sys
from typing import NoReturn


def fail(message: str, prog: str) -> NoReturn:
    """Print one error line for ``prog`` and exit with status 2."""
    print(f"{prog}: error: {message}", file=sys.stderr)
    sys.exit(2)


class OneLineParser(argparse.ArgumentParser):
    """argparse parser whose usage errors are one line (no usage dump), exit 2."""

    def error(self, message: str) -> NoReturn:
        fail(message, self.prog)
