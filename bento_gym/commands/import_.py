"""``bento-gym import FILE --out STREAM.parquet``: a real arm's CSV or Parquet log as a stream.

Names the log's columns (``--columns`` for a header-less CSV, ``--map`` for its own headers),
converts ``--units`` to SI, takes the rate from ``--rate-hz`` or a ``time`` column, optionally
resamples (``--resample-hz 30 --resample hold|linear``, hold by default: see
:mod:`bento_gym.importing`), writes the stream and prints a summary.
"""

from __future__ import annotations

import argparse

__all__ = ["configure", "main"]


def configure(parser: argparse.ArgumentParser) -> None:
    """Add this subcommand's arguments to ``parser``."""
    from bento_gym.importing import RESAMPLE_METHODS

    parser.add_argument("file", help="the log: CSV (with or without a header) or Parquet")
    parser.add_argument("--out", required=True, help="the stream file to write (.parquet)")
    parser.add_argument(
        "--columns", default=None, help="names of a header-less CSV's fields: NAME,... ('_' skips)"
    )
    parser.add_argument(
        "--map", default=None, help="rename the file's headers: 'HEADER=signal,...'"
    )
    parser.add_argument(
        "--units",
        default=None,
        help="one unit for all signals or 'signal=unit,...': si, rad, deg, ticks, raw-load "
        "(default si)",
    )
    parser.add_argument("--rate-hz", type=float, default=None, help="the log's rate, if no time")
    parser.add_argument("--resample-hz", type=float, default=None, help="resample, e.g. to 30")
    parser.add_argument(
        "--resample",
        choices=RESAMPLE_METHODS,
        default=RESAMPLE_METHODS[0],
        help="hold (default: the last reading, never a future one) or linear",
    )


def main(args: argparse.Namespace) -> int:
    """Import the log, write the stream and print its summary."""
    from bento_gym.importing import import_log, import_options, summary
    from bento_gym.streams import write_stream

    options = import_options(
        columns=args.columns,
        mapping=args.map,
        units=args.units,
        rate_hz=args.rate_hz,
        resample_hz=args.resample_hz,
        resample=args.resample,
        key=lambda name: "--" + name.replace("_", "-"),
    )
    stream = import_log(args.file, options)
    print(summary(stream))
    print(f"wrote {write_stream(stream, args.out)}")
    return 0
