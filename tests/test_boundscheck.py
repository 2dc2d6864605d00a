"""Re-run the kernel test files with numba's bounds checking on.

Numba reads ``NUMBA_BOUNDSCHECK`` once, at import, so the kernels' own test suites run again in a
fresh interpreter with it set (and a fresh compilation cache, so no kernel compiled without the
checks is reused). An out-of-bounds index in any kernel then raises ``IndexError`` there.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

KERNEL_SUITES = {
    "representations": (
        "tests/test_representations/test_tile_coding.py",
        "tests/test_representations/test_tiles3_api.py",
        "tests/test_representations/test_kanerva.py",
        "tests/test_representations/test_selective_kanerva.py",
        "tests/test_representations/test_skc_filter.py",
        "tests/test_representations/test_selection.py",
        "tests/test_representations/test_properties.py",
    ),
    "agents": (
        "tests/test_agents/test_td.py",
        "tests/test_agents/test_gvf.py",
        "tests/test_agents/test_returns.py",
    ),
    "sensors": ("tests/test_bento_gym/sim/test_sensors.py",),
}
"""The test files that call compiled kernels, one interpreter per package (wrappers, logs and
plots stay out: they call no kernel of their own)."""
ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
@pytest.mark.parametrize("package", KERNEL_SUITES)
def test_kernel_suite_passes_with_boundscheck(package, tmp_path):
    env = dict(os.environ, NUMBA_BOUNDSCHECK="1", NUMBA_CACHE_DIR=str(tmp_path / "numba-cache"))
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "pytest",
            *KERNEL_SUITES[package],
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
