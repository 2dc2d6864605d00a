"""A custom config: write a small experiment as TOML, check it, run it, draw its figures.

The same file runs from the shell as ``bento-gym run custom.toml --out DIR``. Every key is
checked before anything runs (docs/guide/configs.md lists them); a mistyped one is refused
in one line naming it.

    python examples/custom_config.py --trials 3 --out results/examples/custom
"""

from __future__ import annotations

import argparse
from pathlib import Path

from bento_gym.experiment import draw_all, load_config, run_experiment

CONFIG = """\
[experiment]
name = "custom"
description = "tile coding against SKC at 2-D and 8-D on one short stream"

[streams]
seeds = [0]
trials = {trials}

[sensors]
subsets = ["2d", "8d"]

[gvf]
cumulant = "shoulder_position"
gamma = 0.9
lambda = 0.99
alpha = 0.001

[tile_coding]
tiles = [4]
tilings = [8]
memory = [4096]

[selective_kanerva]
prototypes = [500, 1000]
eta = [0.025]
seeds = [0]

[run]
timing_steps = 100
timing_warmup = 10
"""


def main(argv: list[str] | None = None) -> None:
    """Write ``--out``/custom.toml, run it into ``--out`` in this process, draw the figures."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--trials", type=int, default=3, help="sorting trials (default 3)")
    parser.add_argument("--out", default="results/examples/custom", help="results directory")
    args = parser.parse_args(argv)

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "custom.toml"
    path.write_text(CONFIG.format(trials=args.trials))
    config = load_config(path)
    results = run_experiment(config, out, jobs=1, progress=False)
    print(results[["representation", "dims", "n_features", "mae"]].to_string(index=False))
    for written in draw_all(out, title=config.experiment.name):
        print(f"wrote {written}")


if __name__ == "__main__":
    main()
