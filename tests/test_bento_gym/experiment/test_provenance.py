"""Provenance: experiment.json and every results row say what produced them."""

import json

import pytest

from bento_gym import provenance
from bento_gym.arm import MODEL_VERSION
from bento_gym.experiment import load_config, run_experiment

TINY = """
[experiment]
name = "tiny"

[streams]
seeds = [0]
trials = 2

[sensors]
subsets = ["2d"]

[tile_coding]
tiles = [4]
tilings = [4]
memory = [256, 4096]

[run]
timing_steps = 20
timing_warmup = 2
"""


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    root = tmp_path_factory.mktemp("provenance")
    (root / "tiny.toml").write_text(TINY)
    config = load_config(root / "tiny.toml")
    results = run_experiment(config, root / "out", jobs=1, progress=False)
    return config, root / "out", results


def test_rows_record_version_commit_model_and_cpu(run):
    _, _, results = run
    expected = {
        "package_version": provenance.version_of("bento-gym"),
        "git_commit": provenance.git_commit(),
        "model_version": MODEL_VERSION,
        "cpu": provenance.cpu_model(),
    }
    assert set(provenance.ROW_COLUMNS) == set(expected)
    for column, value in expected.items():
        assert results[column].tolist() == [value] * len(results), column


def test_experiment_json_records_the_provenance(run):
    _, out, _ = run
    data = json.loads((out / "experiment.json").read_text())
    record = data["provenance"]
    assert record["model_version"] == MODEL_VERSION
    assert record["package_version"] == provenance.version_of("bento-gym")
    assert record["git_commit"] == provenance.git_commit()
    for library in ("numpy", "numba", "mujoco", "gymnasium", "pandas"):
        assert record["libraries"][library] == provenance.version_of(library)
    assert record["machine"]["cpu"] == provenance.cpu_model()
    assert record["machine"]["cpus_on_machine"] >= record["machine"]["cpus_usable"] >= 1
    assert record["started"] <= record["finished"]  # ISO 8601 in UTC sorts as time
    assert record["runs_already_done"] == 0
    config = record["config"]  # resolved: defaults filled in, not just the file's keys
    assert config["tables"]["tile_coding"]["memory"] == [256, 4096]
    assert config["gvf"]["gamma"] == 0.9 and config["run"]["eval_fraction"] == 0.1
    # the fingerprint a resume compares is still there, beside the provenance
    assert {"trials", "gvf", "run"} <= set(data)


def test_a_resume_says_how_many_runs_were_done(run, capsys):
    config, out, results = run
    again = run_experiment(config, out, jobs=1, progress=True)
    assert f"resuming: {len(results)} of {len(results)} runs already done" in (
        capsys.readouterr().err
    )
    assert again.equals(results)
    record = json.loads((out / "experiment.json").read_text())["provenance"]
    assert record["runs_already_done"] == len(results)


def test_figures_show_the_commit_and_cpu_and_tables_have_captions(run):
    from bento_gym.experiment import draw_all
    from bento_gym.experiment.figures import BEST_CAPTION, TABLE1_CAPTION, _footer

    _, out, results = run
    footer = _footer(results)
    commit = provenance.git_commit()
    assert provenance.cpu_model() in footer
    assert commit is None or commit[:12] in footer
    draw_all(out, by="dims", metric="mae_normalised")
    assert (out / "table1.md").read_text().startswith(TABLE1_CAPTION + "\n\n| ")
    assert (out / "best.md").read_text().startswith(BEST_CAPTION + "\n\n| ")
    for column in ("fits", "largest_run", "bound"):
        assert f"`{column}`" in TABLE1_CAPTION


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [({"metric": "rmse"}, "metric: expected one of mae, mae_normalised"),
     ({"by": "stream"}, "by: expected one of coder, dims")],
)  # fmt: skip
def test_bad_figure_options_are_one_line_errors(run, kwargs, message):
    from bento_gym.experiment import draw_all

    with pytest.raises(ValueError, match=message):
        draw_all(run[1], **kwargs)
