"""The ``bento-gym`` command line: one subcommand per module in :mod:`bento_gym.commands`.

Each subcommand module (named after it, a Python keyword with a trailing ``_``: ``import_``)
defines ``HELP`` (one line), ``configure(parser)`` adding its arguments, and
``main(args) -> int``. A ``ValueError`` or an ``OSError`` (a missing file, a read-only or full
disk, a directory given as a file, an unreachable scheduler) raised by a subcommand is printed
as one line, with exit code 2.
"""

from __future__ import annotations

import argparse
import importlib
import keyword
import sys

from bento_gym.provenance import version_of

__all__ = ["main"]

SUBCOMMANDS: dict[str, str] = {
    "run": "Run an experiment config's grid (representations x dims x seeds x streams).",
    "bench": "Measure Table I and per-step latency of coders and learners.",
    "simulate": "Simulate the Bento Arm sorting session and write streams as Parquet.",
    "plot": "Redraw the figures and tables of a finished run from DIR/results.parquet.",
    "render": "Render a sorting trial of the simulated arm to a video or GIF.",
    "import": "Import a real arm's CSV or Parquet log as a stream (names, units, rate).",
    "warmup": "Compile every kernel the configs use (first run only; cached on disk).",
}


def _build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="bento-gym",
        description="Bento Arm sensor streams, sparse coders and GVF learners: "
        "reproduce Travnik & Pilarski (ICORR 2017) and go past it.",
    )
    parser.add_argument(
        "--version",
        action="version",
        version=f"%(prog)s {version_of('bento-gym') or 'unknown (not installed)'}",
        help="print the installed version of bento-gym and exit",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, help_text in SUBCOMMANDS.items():
        module = importlib.import_module(
            f"bento_gym.commands.{name}{'_' * keyword.iskeyword(name)}"
        )
        sub_parser = sub.add_parser(name, help=help_text, description=help_text)
        module.configure(sub_parser)
        sub_parser.set_defaults(_module=module)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` and run the chosen subcommand; return its exit code."""
    args = _build_parser().parse_args(argv)
    try:
        return int(args._module.main(args) or 0)
    except (ValueError, OSError) as exc:  # bad input or environment: one line, no traceback
        message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"bento-gym {args.command}: error: {message}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"bento-gym {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
