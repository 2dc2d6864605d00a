"""``bento-gym run``: not built yet (see its issue)."""

from __future__ import annotations

import argparse
import sys


def configure(parser: argparse.ArgumentParser) -> None:
    """Add this subcommand's arguments to ``parser``."""
    parser.description = (parser.description or "") + " (not built yet)"


def main(args: argparse.Namespace) -> int:
    """Report that the subcommand is not built yet."""
    print("bento-gym run: not built yet", file=sys.stderr)
    return 1
