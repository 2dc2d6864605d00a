"""bento-gym bench: the command's JSON, the Table I search logic, the step-timing helpers.

Speed is never asserted here; only structure, consistency and the search's bookkeeping.
"""

import json
import os

import numba
import numpy as np
import pytest

from bento_gym import cli, timing
from bento_gym.bench import latency, scaling, table1, targets, workloads
from bento_gym.commands.bench import SECTIONS
from bento_gym.experiment.coders import tc_tiles
from bento_gym.paper import TABLE1


@pytest.fixture(scope="module")
def bench_json(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench") / "bench.json"
    allowed = os.sched_getaffinity(0)
    assert cli.main(["bench", "--quick", "--json", str(out)]) == 0
    assert os.sched_getaffinity(0) == allowed  # the command unpins when it is done
    return out, json.loads(out.read_text())


def _positive_summary(summary, n=None):
    assert 0 < summary["median_us"] <= summary["p99_us"] <= summary["max_us"]
    if n is not None:
        assert summary["n"] == n


@pytest.mark.slow  # shares the ~20-50 s quick run of the whole command
def test_json_has_every_section_and_meta(bench_json):
    _, result = bench_json
    assert set(result) == {*SECTIONS, "targets", "meta"}
    assert result["meta"]["sections"] == list(SECTIONS)
    assert result["meta"]["quick"] is True
    assert result["meta"]["numba_threads"] == 1
    assert result["meta"]["core"] in os.sched_getaffinity(0)
    assert result["meta"]["seconds"] > 0


@pytest.mark.slow  # shares the ~20-50 s quick run of the whole command
def test_table1_rows_cover_the_paper_and_are_consistent(bench_json):
    _, result = bench_json
    rows = result["table1"]
    budgets = [r["limits"]["budget_ms"] for r in rows]
    paper_budget = table1.QUICK.budget_ms
    assert sorted(set(budgets)) == pytest.approx([paper_budget / 3, paper_budget], rel=0.01)
    for budget in set(budgets):
        at = [r for r in rows if r["limits"]["budget_ms"] == budget]
        assert sorted((r["representation"], r["dims"]) for r in at) == sorted(TABLE1)
    for r in rows:
        limits = r["limits"]
        assert r["paper"] == TABLE1[(r["representation"], r["dims"])][0]
        assert r["ratio"] == pytest.approx(r["max_features"] / r["paper"])
        assert r["bound"] in ("time", "memory")
        assert r["max_features"] > 0
        timed = [t for t in r["trials"] if "median_us" in t]
        fits = [
            t for t in timed if not t["over_memory"] and t["median_us"] <= limits["budget_ms"] * 1e3
        ]
        best = max(fits, key=lambda t: t["n_features"])
        assert best["n_features"] == r["max_features"]
        assert best["median_us"] == r["median_step_us"]
        assert r["median_encode_us"] > 0 and r["median_learn_us"] > 0
        assert best["bytes"] == r["bytes"] <= limits["memory_bytes"]
        misses = [t for t in r["trials"] if t not in fits]
        if misses:
            # the bracket closed: the smallest miss lies just above the answer, and says why
            smallest = min(misses, key=lambda t: t["n_features"])
            assert r["max_features"] < smallest["n_features"]
            assert smallest["n_features"] <= r["max_features"] * (1 + limits["rel_tol"]) + 1
            assert r["bound"] == ("memory" if smallest["over_memory"] else "time")
        else:
            assert r["bound"] == "memory"
        for t in r["trials"]:
            assert t["bytes"] > 0
            assert t["over_memory"] == (t["bytes"] > limits["memory_bytes"])
        for t in timed:
            assert t["steps"] >= limits["min_steps"]
            assert t["n_active"] >= 1 and t["median_us"] > 0


@pytest.mark.slow  # shares the ~20-50 s quick run of the whole command
def test_latency_rows_split_the_step(bench_json):
    _, result = bench_json
    rows = result["latency"]["rows"]
    assert [r["setting"] for r in rows] == [s.label() for s in latency.SETTINGS]
    for r in rows:
        for part in ("encode", "learn", "step"):
            _positive_summary(r[part], n=result["latency"]["steps"])
        # every step is its encode plus its learn, so its worst case bounds both of theirs
        assert r["step"]["max_us"] >= max(r["encode"]["max_us"], r["learn"]["max_us"])
        assert isinstance(r["preemptions"], int) and r["preemptions"] >= 0


@pytest.mark.slow  # shares the ~20-50 s quick run of the whole command
def test_coders_rows_name_each_peer_and_ratio(bench_json):
    _, result = bench_json
    coders = result["coders"]
    rows = coders["rows"]
    assert [r["peer"] for r in rows] == [
        "numpy argpartition SKC",
        "faiss IndexFlatL2 online",
        "faiss IndexFlatL2 batch",
        "PyFixedReps (Rust)",
        "plain-Python tiles3",
    ]
    for r in rows:
        _positive_summary(r["ours"])
        _positive_summary(r["peer_result"])
        assert r["speedup"] == pytest.approx(r["peer_result"]["median_us"] / r["ours"]["median_us"])
    online = rows[0]["ours"]["median_us"]
    assert rows[1]["ours"]["median_us"] == online
    for f in coders["floors"]:
        assert f["floor_us"] > 0 and f["over_floor"] == pytest.approx(f["ours_us"] / f["floor_us"])
    assert coders["floors"][0]["ours_us"] == online
    batch = coders["batch"]
    assert batch["batch_us"] == rows[2]["ours"]["median_us"]
    assert batch["speedup"] == pytest.approx(online / batch["batch_us"])
    for where in (coders["cpu"], result["meta"]["cpu_target"]):
        assert where["simd"] in ("avx512f", "avx2", "avx", "sse4.2", "none")
        assert where["numba_cpu"] and where["model"] == result["meta"]["cpu"]


@pytest.mark.slow  # shares the ~20-50 s quick run of the whole command
def test_scaling_points_and_figure(bench_json):
    out, result = bench_json
    points = result["scaling"]["points"]
    for impl in scaling.IMPLEMENTATIONS:
        ks = [
            p["n_features"]
            for p in points
            if p["implementation"] == impl and p["sweep"] == "n_features"
        ]
        dims = [p["dims"] for p in points if p["implementation"] == impl and p["sweep"] == "dims"]
        assert ks == list(scaling.QUICK_K_SWEEP)
        assert dims == list(scaling.QUICK_DIMS_SWEEP)
    assert all(p["median_us"] > 0 for p in points)
    figure = out.parent / "bench_scaling.png"
    assert result["scaling"]["figure"] == str(figure)
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow  # shares the ~20-50 s quick run of the whole command
def test_targets_are_the_measured_ratios_against_their_goals(bench_json):
    _, result = bench_json
    got = {t["target"]: t for t in result["targets"]}
    coders = result["coders"]
    numpy_row, faiss_row, _, rust_row, _ = coders["rows"]
    name = numpy_row["name"]
    # each coder target, derived here from the section's raw times
    expected = {
        f"{name} vs numpy argpartition SKC, x faster": (
            numpy_row["peer_result"]["median_us"] / numpy_row["ours"]["median_us"],
            ">=",
            30.0,
        ),
        f"{name} vs faiss IndexFlatL2 online, x faster": (
            faiss_row["peer_result"]["median_us"] / faiss_row["ours"]["median_us"],
            ">=",
            10.0,
        ),
        f"{rust_row['name']} vs PyFixedReps (Rust), x faster": (
            rust_row["peer_result"]["median_us"] / rust_row["ours"]["median_us"],
            ">=",
            2.0,
        ),
        f"{name} batch vs online per observation, x faster": (
            coders["batch"]["online_us"] / coders["batch"]["batch_us"],
            ">=",
            2.0,
        ),
        f"{name} ours / floor": (
            coders["floors"][0]["ours_us"] / coders["floors"][0]["floor_us"],
            "<=",
            3.0,
        ),
    }
    for what, (measured, direction, goal) in expected.items():
        t = got[what]
        assert t["measured"] == pytest.approx(measured)
        assert (t["direction"], t["goal"]) == (direction, goal)
        assert t["met"] == (measured >= goal if direction == ">=" else measured <= goal)
    skc_latency = next(r for r in result["latency"]["rows"] if r["representation"] == "skc")
    tail = got["12-D SKC K=8000 step p99 / median"]
    ratio = skc_latency["step"]["p99_us"] / skc_latency["step"]["median_us"]
    assert tail["measured"] == pytest.approx(ratio) and tail["met"] == (ratio <= 2.0)
    for r in result["table1"]:
        prefix = f"Table I {r['limits']['budget_ms']:.4g} ms {r['representation']} {r['dims']}-D"
        if r["representation"] == "skc":
            assert got[f"{prefix}: x paper"]["met"] == (r["max_features"] / r["paper"] >= 1000)
        else:
            assert got[f"{prefix}: memory-bound (1 = yes)"]["met"] == (r["bound"] == "memory")
    assert not any(
        t["target"].endswith(" us") and "learner" not in t["target"] for t in got.values()
    )


def test_default_runs_every_section_and_bad_only_is_rejected(capsys):
    parser_args = cli._build_parser().parse_args(["bench"])
    assert parser_args.only == list(SECTIONS)
    with pytest.raises(SystemExit) as exc:
        cli.main(["bench", "--only", "table1,nope"])
    assert exc.value.code == 2
    assert "--only takes a comma-separated subset" in capsys.readouterr().err


def test_only_runs_the_chosen_sections_and_skips_the_figure(tmp_path, capsys):
    out, figure = tmp_path / "b.json", tmp_path / "fig.png"
    argv = ["bench", "--quick", "--only", "coders", "--json", str(out), "--figure", str(figure)]
    assert cli.main(argv) == 0
    assert set(json.loads(out.read_text())) == {"coders", "targets", "meta"}
    assert not figure.exists()
    assert "no figure" in capsys.readouterr().out


@pytest.mark.parametrize("bad", ["0", "-1", "lots"])
def test_bad_memory_cap_is_rejected(bad, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["bench", "--memory-gib", bad])
    assert exc.value.code == 2
    assert "--memory-gib" in capsys.readouterr().err


def _cost_model(us_per_feature, bytes_per_feature, fixed_bytes=0):
    def measure(setting, limits, seed=0):
        n = setting.n_features
        return {
            "n_features": n,
            "n_active": 1,
            "bytes": fixed_bytes + bytes_per_feature * n,
            "steps": limits.min_steps,
            "median_us": us_per_feature * n,
            "p99_us": us_per_feature * n,
            "max_us": us_per_feature * n,
            "encode_median_us": us_per_feature * n / 2,
            "learn_median_us": us_per_feature * n / 2,
            "over_memory": False,
        }

    return measure


def test_search_bisects_to_the_time_budget(monkeypatch):
    # 0.01 us per feature: a 100 ms budget fits exactly 10**7 features
    monkeypatch.setattr(table1, "measure", _cost_model(0.01, 100))
    limits = table1.SearchLimits(memory_bytes=2**40, rel_tol=0.01)
    row = table1.search("skc", 12, limits)
    assert row["bound"] == "time"
    assert 10**7 / 1.01 <= row["max_features"] <= 10**7
    assert row["ratio"] == row["max_features"] / 10883


def test_search_stops_at_the_memory_cap(monkeypatch):
    # 100 bytes per feature plus 1 MB fixed: a 1 GB cap holds 9.99e6 features, time never binds
    monkeypatch.setattr(table1, "measure", _cost_model(1e-9, 100, fixed_bytes=10**6))
    limits = table1.SearchLimits(memory_bytes=10**9, rel_tol=0.01)
    row = table1.search("tc", 2, limits)
    assert row["bound"] == "memory"
    assert (10**9 - 10**6) / 100 / 1.01 <= row["max_features"] <= (10**9 - 10**6) / 100
    assert row["bytes"] <= 10**9
    assert max(t["bytes"] for t in row["trials"]) <= 10**9


def test_search_bisects_when_memory_grows_in_steps(monkeypatch):
    # memory that doubles in steps (a power-of-two hash table) defeats linear extrapolation:
    # the over-cap builds are not timed, and the search bisects down to the cap
    def measure(setting, limits, seed=0):
        n = setting.n_features
        held = 64 * 2 ** int(np.ceil(np.log2(n)))
        if held > limits.memory_bytes:
            return {"n_features": n, "bytes": held, "over_memory": True}
        return {**_cost_model(1e-9, 0)(setting, limits), "bytes": held}

    monkeypatch.setattr(table1, "measure", measure)
    # a 100 MiB cap holds the 64 MiB table of up to 2**20 features; linear extrapolation from
    # 2**19 and 2**20 features overshoots it
    row = table1.search("tc", 8, table1.SearchLimits(memory_bytes=100 * 2**20, rel_tol=0.01))
    assert row["bound"] == "memory"
    assert 2**20 / 1.01 <= row["max_features"] <= 2**20
    assert any(t["over_memory"] for t in row["trials"])


def test_search_reports_zero_when_the_smallest_size_misses(monkeypatch):
    monkeypatch.setattr(table1, "measure", _cost_model(1e3, 1))
    row = table1.search("skc", 2, table1.SearchLimits())
    assert row["max_features"] == 0 and len(row["trials"]) == 1
    assert "misses the budget" in table1.report([row])


def test_run_rejects_a_bad_memory_cap():
    with pytest.raises(ValueError, match="memory_bytes"):
        table1.run(quick=True, memory_bytes=0)


class _Holder:
    def __init__(self):
        self.a = np.zeros(1000)
        self.same = self.a
        self.inner = type("Inner", (), {})()
        self.inner.b = np.zeros((10, 10), dtype=np.int32)
        self.frozen = np.ones(5)
        self.frozen.flags.writeable = False  # read-only arrays count too


def test_footprint_counts_each_array_once_one_level_deep():
    holder = _Holder()
    assert workloads.footprint_bytes(holder) == 8000 + 400 + 40
    assert workloads.footprint_bytes(holder, holder) == 8000 + 400 + 40


def test_tc_tiles_reach_the_requested_features():
    for n, d, m in [(10**6, 2, 16), (10**8, 12, 16), (100, 8, 16), (5000, 3, 8)]:
        tiles = tc_tiles(n, d, m)
        assert tiles >= 2 and m * tiles**d >= n
        assert tiles == 2 or m * (tiles - 1) ** d < n


def test_time_steps_times_every_step_after_warmup():
    setting = workloads.Setting("tc", 3, 4096, tilings=4)
    coder, learner = workloads.build(setting)
    out = workloads.time_steps(coder, learner, workloads.observations(3, 7), n=25, warmup=3)
    assert set(out) == {"encode", "learn", "step"}
    assert all(v.shape == (25,) and (v > 0).all() for v in out.values())
    np.testing.assert_array_equal(out["step"], out["encode"] + out["learn"])


def test_observations_are_seeded_in_the_unit_cube():
    a, b = workloads.observations(5, 100, seed=3), workloads.observations(5, 100, seed=3)
    np.testing.assert_array_equal(a, b)
    assert a.shape == (100, 5) and (a >= 0).all() and (a < 1).all()
    assert not np.array_equal(a, workloads.observations(5, 100, seed=4))


def test_setting_rejects_bad_values():
    with pytest.raises(ValueError, match="representation"):
        workloads.Setting("rbf", 2, 10)
    with pytest.raises(ValueError, match="dims must be >= 1, got 0"):
        workloads.Setting("tc", 0, 10)
    with pytest.raises(ValueError, match="n_features"):
        workloads.Setting("skc", 2, 0)
    with pytest.raises(ValueError, match="eta"):
        workloads.Setting("skc", 2, 100, eta=1.5)


def test_one_core_pins_to_an_allowed_core_and_restores():
    allowed, threads = os.sched_getaffinity(0), numba.get_num_threads()
    with timing.one_core() as core:
        assert core in allowed and os.sched_getaffinity(0) == {core}
        assert numba.get_num_threads() == 1
        assert timing.pin_to_one_core() == core  # pinning again keeps the core
    assert os.sched_getaffinity(0) == allowed and numba.get_num_threads() == threads


def test_summarize_and_sample():
    summary = timing.summarize_ns(np.array([1000, 2000, 3000, 4000, 100000]))
    assert summary == {"median_us": 3.0, "p99_us": pytest.approx(96.16), "max_us": 100.0, "n": 5}
    calls = []
    samples = timing.sample_ns(lambda: calls.append(1), n=7, warmup=3)
    assert len(calls) == 10 and samples.shape == (7,) and (samples >= 0).all()
    with pytest.raises(ValueError, match="n must be"):
        timing.sample_ns(lambda: None, n=0)


def test_targets_compare_each_measurement_with_its_goal():
    limits = {"budget_ms": 100.0}
    result = {
        "table1": [
            {
                "representation": "skc",
                "dims": 2,
                "ratio": 1000.0,
                "bound": "time",
                "limits": limits,
            },
            {
                "representation": "skc",
                "dims": 12,
                "ratio": 999.0,
                "bound": "memory",
                "limits": limits,
            },
            {"representation": "tc", "dims": 8, "ratio": 5.0, "bound": "time", "limits": limits},
            {
                "representation": "tc",
                "dims": 8,
                "ratio": 5.0,
                "bound": "memory",
                "limits": {"budget_ms": 1000 / 30},
            },
        ],
        "latency": {
            "rows": [
                {
                    "representation": "skc",
                    "dims": 12,
                    "n_features": 8000,
                    "step": {"median_us": 10.0, "p99_us": 25.0},
                }
            ]
        },
        "coders": {
            "rows": [
                {"name": "x", "peer": "p", "speedup": 2.5, "target_speedup": 3.0},
                {"name": "x", "peer": "f", "speedup": 3.0, "target_speedup": 3.0},
                {"name": "y", "peer": "q", "speedup": None, "target_speedup": 3.0},
                {"name": "z", "peer": "r", "speedup": 9.0},
            ],
            "floors": [
                {"name": "x", "over_floor": 3.5, "target": 3.0},
                {"name": "w", "over_floor": 1.0, "target": 3.0},
                {"name": "v", "over_floor": 9.0},
            ],
            "batch": {"name": "x", "speedup": 2.0, "target": 2.0},
        },
        "learner": {"target": {"n_features": 10**6, "active": 32, "limit_us": 3.0}},
        "simulation": {
            "speed_x": 150.0,
            "target_x": 100.0,
            "outside_share": 0.2,
            "outside_target": 0.15,
        },
    }
    met = {t["target"]: t["met"] for t in targets.evaluate(result)}
    assert met == {
        "Table I 100 ms skc 2-D: x paper": True,
        "Table I 100 ms skc 12-D: x paper": False,
        "Table I 100 ms tc 8-D: memory-bound (1 = yes)": False,
        "Table I 33.33 ms tc 8-D: memory-bound (1 = yes)": True,
        "12-D SKC K=8000 step p99 / median": False,
        "x vs p, x faster": False,
        "x vs f, x faster": True,
        "x ours / floor": False,
        "w ours / floor": True,
        "x batch vs online per observation, x faster": True,
        "simulated stream, x real time": True,
        "simulated stream, share of time outside mj_step": False,
    }  # no learner median (a quick run), no peer result, no goal: those targets are left out
    text = targets.report(targets.evaluate(result))
    assert "MISSED" in text and "(goal <= 3)" in text and "(goal >= 3)" in text


def test_learner_targets_check_the_step_and_its_ratio_to_the_compiled_run():
    learner = {"n_features": 10**6, "active": 32, "limit_us": 3.0, "median_us": 2.0}
    result = {"learner": {"target": learner | {"over_run": 1.6, "over_run_limit": 1.5}}}
    met = {t["target"]: t["met"] for t in targets.evaluate(result)}
    assert met == {
        "learner step, 1e+06 features, 32 active, us": True,
        "learner step / compiled run per step, 1e+06 features": False,
    }


@pytest.mark.slow  # shares the ~20-50 s quick run of the whole command
def test_first_run_pairs_a_cold_and_a_warm_run(bench_json):
    _, result = bench_json
    first = result["first_run"]
    assert first["quick"] is True and len(first["pairs"]) == 1
    pair = first["pairs"][0]
    assert pair["cold_s"] > 0 and pair["warm_s"] > 0
    assert pair["ratio"] == pytest.approx(pair["cold_s"] / pair["warm_s"])
    assert first["median_ratio"] == pytest.approx(pair["ratio"])
    # a quick pair runs another config than the target's: no first-run target is reported
    assert not [t for t in result["targets"] if t["target"].startswith("first run")]


def test_the_first_run_target_is_the_median_ratio_of_full_pairs():
    pairs = [{"cold_s": c, "warm_s": 10.0, "ratio": c / 10.0} for c in (14.0, 16.0, 30.0)]
    full = {"quick": False, "pairs": pairs, "median_ratio": 1.6, "max_ratio": 1.5}
    (target,) = [t for t in targets.evaluate({"first_run": full}) if "first run" in t["target"]]
    assert target["measured"] == 1.6 and target["direction"] == "<=" and not target["met"]
    met = targets.evaluate({"first_run": full | {"median_ratio": 1.4}})
    assert [t["met"] for t in met if "first run" in t["target"]] == [True]
