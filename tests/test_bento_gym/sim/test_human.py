"""The human-like operator: its targets measured on a recorded session, its control modes on an
ideal arm, its stream columns, and its bad input."""

import hashlib
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

import bento_gym
from bento_gym import HumanOperator, SortingOperator, record_stream
from bento_gym.arm import BIN_SHOULDER, HOME, action_to_goal
from bento_gym.experiment.config import load_config, parse_config
from bento_gym.human import (
    APPROACH_OFFSET,
    APPROACH_TOLERANCE,
    DEFAULT_JOINTS,
    SWITCH_DELAY,
    TRIAL_TIMEOUT,
)
from bento_gym.human import VERSION as HUMAN_VERSION
from bento_gym.operator import make_operator
from bento_gym.recording import simulate_streams
from bento_gym.sensors import TICK
from bento_gym.signals import JOINTS, SIGNALS
from bento_gym.streams import COLUMNS, OPERATOR_COLUMNS, read_stream, validate_stream

CONFIGS = Path(__file__).parents[3] / "configs"


@pytest.fixture(scope="module")
def session():
    """A recorded session of the human operator in sequential mode, measured below."""
    return record_stream(seed=2, n_trials=36, operator="human")


def _durations(df):
    return df.groupby("trial")["time"].agg(lambda t: t.max() - t.min() + 1 / 30)


def _retried_grasps(df, closed=0.75, opened=0.9):
    """Per trial: did the gripper close and open again before the object was carried?"""
    out = {}
    for trial, rows in df.groupby("trial"):
        carried = np.flatnonzero(rows["phase"].to_numpy() == "carry")
        grip = rows["gripper_position"].to_numpy()[: carried[0] if len(carried) else len(rows)]
        was_closed = np.flatnonzero(grip < closed)
        out[trial] = bool(len(was_closed) and (grip[was_closed[0] :] > opened).any())
    return pd.Series(out)


def _sorted(df):
    objects = df.groupby("trial")["object"].first()
    return pd.Series(df.attrs["landed"], index=objects.index) == objects


def test_a_session_meets_the_targets(session):
    durations = _durations(session)
    cv = durations.std() / durations.mean()
    retried = _retried_grasps(session)
    success = _sorted(session).mean()
    print(
        f"duration {durations.mean():.1f} s, CV {cv:.3f}, retried grasps {retried.mean():.3f}, "
        f"sorted {success:.3f}"
    )
    assert cv >= 0.15
    assert retried.mean() >= 0.02
    assert session["trial"].nunique() == 36  # no trial dropped, failed ones included
    assert success == 1.0


def test_every_object_is_sorted_in_the_end(session):
    assert _sorted(session).all()
    # Every trial ended with its object at rest (none was cut short by the timeout).
    assert None not in session.attrs["landed"]
    assert (_durations(session) < TRIAL_TIMEOUT).all()


def test_the_hand_is_lined_up_over_the_object_before_each_descent(session):
    """Where the elbow brings the open hand down (before the carry), the shoulder is aimed."""
    aim = HOME[JOINTS.index("shoulder")] + APPROACH_OFFSET
    elbow = JOINTS.index("elbow")
    errors = []
    for _, rows in session.groupby("trial"):
        carried = np.flatnonzero(rows["phase"].to_numpy() == "carry")
        rows = rows.iloc[: carried[0] if len(carried) else len(rows)]
        # One run per selection of a joint (sequential: only the selected joint moves).
        for _, run in rows.groupby(rows["switch"].cumsum()):
            position = run["elbow_position"].to_numpy()
            if run["active_joint"].iloc[0] == elbow and position[-1] - position[0] > 0.05:
                errors.append(abs(run["shoulder_position"].iloc[0] - aim))
    assert len(errors) >= 36  # at least one descent per trial
    # Within the tolerance, give or take the encoder's tick of quantisation and servo jitter.
    assert max(errors) <= APPROACH_TOLERANCE + 2 * TICK


def test_session_columns_follow_the_schema(session):
    assert tuple(session.columns) == (*COLUMNS, *OPERATOR_COLUMNS)
    assert session["switch"].dtype == np.int64 and session["active_joint"].dtype == np.int64
    pd.testing.assert_frame_equal(validate_stream(session), session)
    # The active joint changes exactly on the switch events, one step along the list each.
    order = [JOINTS.index(j) for j in DEFAULT_JOINTS]
    active, switch = session["active_joint"].to_numpy(), session["switch"].to_numpy()
    assert np.array_equal(active[1:] != active[:-1], switch[1:] == 1)
    switched = switch[1:] == 1
    for before, after in zip(active[:-1][switched], active[1:][switched], strict=True):
        assert order.index(after) == (order.index(before) + 1) % len(order)
    gaps = np.diff(np.flatnonzero(switch))
    assert gaps.min() >= round(SWITCH_DELAY["sequential"] * 30)


def test_a_timed_out_trial_is_recorded_as_failed():
    df = record_stream(seed=0, n_trials=2, operator="human", trial_timeout=4.0)
    assert sorted(df["trial"].unique()) == [0, 1]
    assert (_durations(df) < 4.2).all()
    objects = df.groupby("trial")["object"].first().tolist()
    assert len(df.attrs["landed"]) == 2
    assert all(a != b for a, b in zip(df.attrs["landed"], objects, strict=True))


def test_same_seed_same_stream_other_seed_other_stream():
    a = record_stream(seed=5, n_trials=1, operator="human", mode="joystick")
    b = record_stream(seed=5, n_trials=1, operator="human", mode="joystick")
    pd.testing.assert_frame_equal(a, b)
    assert a.attrs == b.attrs and a.attrs["mode"] == "joystick"
    c = record_stream(seed=6, n_trials=1, operator="human", mode="joystick")
    assert not a[list(SIGNALS)].iloc[:200].equals(c[list(SIGNALS)].iloc[:200])


def _digest(df):
    h = hashlib.sha256()
    for column in df.columns:
        h.update(column.encode())
        values = df[column].to_numpy()
        h.update(values.tobytes() if values.dtype != object else "\0".join(values).encode())
    return h.hexdigest()


def test_scripted_streams_are_bit_identical_to_before_operators():
    df = record_stream(seed=4, n_trials=2)
    assert tuple(df.columns) == COLUMNS
    # _digest of this stream recorded at commit 6f7a944, before the operator= argument existed.
    assert _digest(df) == "6b6dd8a235d77667162a4439d15a02cf8790762da90b0d73d5b7d3c0e41cc17c"


# -- the control modes on an ideal arm (its joints are where the goals are) ---------------------


def _drive(operator, steps, trial=0, bin_name="heavy"):
    """Run the operator on an arm whose joints follow the goals exactly; the goals per step."""
    goal = HOME.copy()
    goals, switches = [], []
    for step in range(steps):
        info = {
            "trial": trial,
            "trial_time": step / 30,
            "object": bin_name,
            "bin_shoulder": BIN_SHOULDER[bin_name],
            "phase": "carry",  # every grasp holds
            "signals": {f"{j}_position": goal[i] for i, j in enumerate(JOINTS)},
        }
        goal = action_to_goal(operator(None, info))
        goals.append(goal)
        switches.append(operator.column_values())
    return np.array(goals), np.array(switches)


@pytest.mark.parametrize("mode", ["sequential", "joystick"])
def test_only_the_active_joints_move(mode):
    operator = HumanOperator(seed=1, mode=mode)
    goals, columns = _drive(operator, 900)
    pairs = {JOINTS.index(j): k // (1 if mode == "sequential" else 2) for k, j in
             enumerate(DEFAULT_JOINTS)}  # fmt: skip
    moved = np.abs(np.diff(goals, axis=0)) > 1e-9
    for step in np.flatnonzero(moved.any(axis=1)):
        groups = {pairs[j] for j in np.flatnonzero(moved[step])}
        assert groups == {pairs[columns[step + 1, 1]]}  # the active (pair's first) joint's group
    assert moved[:, JOINTS.index("wrist_rotation")].sum() == 0
    assert columns[:, 0].sum() > 3  # it switched


def test_it_reaches_the_bin_and_returns_home():
    goals, _ = _drive(HumanOperator(seed=3), 1500)
    assert abs(goals[:, 0].max() - BIN_SHOULDER["heavy"]) < 0.3  # overshoots, then corrects
    np.testing.assert_allclose(goals[-1], HOME, atol=0.1)


def test_fatigue_slows_the_trials():
    def duration(operator, trial):
        goals, _ = _drive(operator, 1500, trial)
        return np.flatnonzero(np.abs(np.diff(goals, axis=0)).max(axis=1) > 0)[-1] / 30

    # Same seed, same draws: the trials differ only by the fatigue factor (1.2 at trial 89),
    # which slows the movements but not the reactions, switches and pauses.
    fresh = np.array([duration(HumanOperator(seed=s), 0) for s in range(4)])
    tired = np.array([duration(HumanOperator(seed=s), 89) for s in range(4)])
    assert (tired > fresh).all() and tired.mean() > 1.05 * fresh.mean()


# -- entry points and bad input ---------------------------------------------------------------


def test_usable_as_a_policy_of_the_env():
    import gymnasium as gym

    env = gym.make("BentoArm/Sorting-v0", sensors="2d", n_trials=1)
    operator = bento_gym.HumanOperator(seed=0, mode="joystick")
    obs, info = env.reset(seed=0)
    for _ in range(60):
        obs, _, _, _, info = env.step(operator(obs, info))
    assert env.observation_space.contains(obs)
    env.close()
    assert isinstance(make_operator("scripted", 0), SortingOperator)
    assert make_operator("human", 0).mode == "sequential"


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"mode": "telepathy"}, r"mode must be one of joystick, sequential"),
        ({"joints": ["shoulder", "elbo", "wrist_flexion", "gripper"]}, r"joints: .*'elbo'"),
        ({"joints": ["shoulder", "elbow", "gripper"]}, r"joints must name each of"),
        ({"mode": "joystick", "joints": [*DEFAULT_JOINTS, "wrist_rotation"]}, r"pair up"),
        ({"switch_delay": 0.01}, r"switch_delay must be >= one control step"),
    ],
)
def test_bad_operator_arguments_are_one_line_errors(kwargs, match):
    with pytest.raises(ValueError, match=match) as info:
        HumanOperator(seed=0, **kwargs)
    assert "\n" not in str(info.value)


def test_bad_operator_names_fail_before_simulating(tmp_path):
    with pytest.raises(ValueError, match="operator must be one of scripted, human"):
        record_stream(seed=0, n_trials=1, operator="robot")
    with pytest.raises(ValueError, match="mode applies to operator 'human' only"):
        record_stream(seed=0, n_trials=1, mode="joystick")
    with pytest.raises(ValueError, match="mode must be one of"):
        simulate_streams([0], 1, tmp_path, operator="human", mode="telepathy")
    assert not list(tmp_path.iterdir())


def test_validate_accepts_streams_with_and_without_the_operator_columns(session):
    short = session.iloc[:40]
    assert tuple(validate_stream(short.drop(columns=list(OPERATOR_COLUMNS))).columns) == COLUMNS
    bad = short.copy()
    bad.loc[5, "switch"] = 2
    with pytest.raises(ValueError, match=r"'switch' must hold integers in 0..1, got 2 at row 5"):
        validate_stream(bad)
    bad = short.copy()
    bad["active_joint"] = bad["active_joint"].astype(float)
    bad.loc[3, "active_joint"] = 1.5
    with pytest.raises(ValueError, match=r"'active_joint' .* at row 3"):
        validate_stream(bad)


def test_simulate_streams_keeps_operators_apart(tmp_path):
    (scripted,) = simulate_streams([3], 1, tmp_path, jobs=1)
    (human,) = simulate_streams([3], 1, tmp_path, jobs=1, operator="human")
    assert scripted.name == "stream_seed3_trials1.parquet"
    assert human.name == "stream_seed3_trials1_human-sequential.parquet"
    df = read_stream(human)
    assert df.attrs["operator"] == "human" and tuple(df.columns[-2:]) == OPERATOR_COLUMNS
    assert read_stream(scripted).attrs["operator"] == "scripted"
    stamp = human.stat().st_mtime_ns
    assert simulate_streams([3], 1, tmp_path, jobs=1, operator="human") == [human]
    assert human.stat().st_mtime_ns == stamp  # reused
    # A stream of another version of the human model is simulated again.
    table = pq.read_table(human)
    meta = json.loads(table.schema.metadata[b"bento_gym"])
    meta["operator_version"] = "human-0"
    pq.write_table(table.replace_schema_metadata({b"bento_gym": json.dumps(meta)}), human)
    simulate_streams([3], 1, tmp_path, jobs=1, operator="human")
    assert read_stream(human).attrs["operator_version"] == HUMAN_VERSION


def test_configs_name_the_operator():
    config = load_config(CONFIGS / "human_sequential.toml")
    assert (config.streams.operator, config.streams.mode) == ("human", "sequential")
    paper = load_config(CONFIGS / "paper_icorr2017.toml")
    assert paper.streams.operator == "scripted"
    assert config.tables == paper.tables and config.gvf == paper.gvf
    data = {"streams": {"seeds": [0], "operator": "robot"}, "tile_coding": {
        "tiles": [2], "tilings": [4], "memory": [64]}}  # fmt: skip
    with pytest.raises(ValueError, match=r"\[streams\]\.operator: expected one of scripted, human"):
        parse_config(data, source="here")
