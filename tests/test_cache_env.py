"""BENTO_GYM_NO_CACHE=1 turns numba's on-disk cache off (it loads pickled index files)."""

import os
import subprocess
import sys

import pytest


@pytest.mark.parametrize(("value", "cached"), [("1", "False"), ("", "True")])
def test_no_cache_env_disables_the_kernel_cache(value, cached):
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_BOUNDSCHECK"}
    env["BENTO_GYM_NO_CACHE"] = value
    out = subprocess.run(
        [sys.executable, "-c", "import representations.config as c; print(c.CACHE)"],
        capture_output=True,
        text=True,
        env=env,
        check=True,
    )
    assert out.stdout.strip() == cached
