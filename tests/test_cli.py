import argparse
import importlib.metadata
import importlib.resources
import subprocess
import sys
from pathlib import Path

import pytest

from bento_gym import cli


def test_help_lists_every_subcommand(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for name in cli.SUBCOMMANDS:
        assert name in out


def test_console_script_help_runs():
    result = subprocess.run(
        [sys.executable, "-m", "bento_gym.cli", "--help"], capture_output=True, text=True
    )
    assert result.returncode == 0, result.stderr
    assert "simulate" in result.stdout


def _parsers(parser):
    yield parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub_parser in action.choices.values():
                yield from _parsers(sub_parser)


def test_every_option_has_help():
    parsers = list(_parsers(cli._build_parser()))
    assert {p.prog.split()[-1] for p in parsers[1:]} == set(cli.SUBCOMMANDS)
    for parser in parsers:
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                continue
            assert action.help, f"{parser.prog}: {action.dest} has no help text"


def test_version_prints_the_installed_version(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"bento-gym {importlib.metadata.version('bento-gym')}"


def test_citation_version_is_the_package_version():
    citation = (Path(__file__).resolve().parents[1] / "CITATION.cff").read_text()
    assert f"\nversion: {importlib.metadata.version('bento-gym')}\n" in citation


def test_each_package_is_typed():
    for package in ("bento_gym", "representations", "agents"):
        assert (importlib.resources.files(package) / "py.typed").is_file(), package
