"""The numba cache flag of bento_gym: one definition, honouring BENTO_GYM_NO_CACHE."""

import os
import subprocess
import sys

import pytest

_PROBE = (
    "from bento_gym import jit, sensors; "
    "print(jit.CACHE, type(sensors.read_servos._cache).__name__)"
)


def _probe(**env_vars: str) -> subprocess.CompletedProcess:
    env = {
        k: v for k, v in os.environ.items() if k not in ("BENTO_GYM_NO_CACHE", "NUMBA_BOUNDSCHECK")
    }
    env.update(env_vars)
    return subprocess.run(
        [sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, check=False
    )


@pytest.mark.parametrize(
    ("env_vars", "expected"),
    [
        ({}, "True FunctionCache"),
        ({"BENTO_GYM_NO_CACHE": "0"}, "True FunctionCache"),
        ({"BENTO_GYM_NO_CACHE": "1"}, "False NullCache"),
        ({"NUMBA_BOUNDSCHECK": "1"}, "False NullCache"),
    ],
)
def test_cache_flag_reaches_the_kernels(env_vars, expected):
    result = _probe(**env_vars)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == expected


def test_bad_no_cache_value_is_a_one_line_error():
    result = _probe(BENTO_GYM_NO_CACHE="yes")
    assert result.returncode != 0
    assert "ValueError: BENTO_GYM_NO_CACHE must be 0 or 1" in result.stderr.splitlines()[-1]
