"""Re-run the kernel test suites with numba's bounds checking on.

Numba reads ``NUMBA_BOUNDSCHECK`` once, at import, so the kernels' own test suites run again in a
fresh interpreter with it set (and a fresh compilation cache, so no kernel compiled without the
checks is reused). An out-of-bounds index in any kernel then raises ``IndexError`` there.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

KERNEL_SUITES = (
    "tests/test_representations",
    "tests/test_agents",
    "tests/test_bento_gym/test_sensors.py",
)
ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
@pytest.mark.parametrize("suite", KERNEL_SUITES)
def test_kernel_suite_passes_with_boundscheck(suite, tmp_path):
    env = dict(os.environ, NUMBA_BOUNDSCHECK="1", NUMBA_CACHE_DIR=str(tmp_path / "numba-cache"))
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "pytest",
            suite,
            "-q",
            "-x",
            "-m",
            "not slow",
            "-p",
            "no:cacheprovider",
        ],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stdout[-4000:] + result.stderr[-2000:]


def test_boundscheck_variable_turns_an_overrun_into_index_error(tmp_path):
    """The mechanism the suites rely on: with the variable set, an overrun raises."""
    code = (
        "import numba, numpy as np\n"
        "f = numba.njit(lambda a, i: a[i])\n"
        "try:\n"
        "    f(np.zeros(3), 3)\n"
        "except IndexError:\n"
        "    print('raised')\n"
    )
    env = dict(os.environ, NUMBA_BOUNDSCHECK="1", NUMBA_CACHE_DIR=str(tmp_path))
    result = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert result.stdout.strip() == "raised", result.stderr
