from bento_gym import SENSOR_SUBSETS, SIGNALS


def test_twenty_five_unique_signals():
    assert len(SIGNALS) == 25
    assert len(set(SIGNALS)) == 25


def test_subsets_are_the_papers():
    assert SENSOR_SUBSETS["2d"] == ("elbow_position", "elbow_load")
    assert len(SENSOR_SUBSETS["8d"]) == 8
    assert len(SENSOR_SUBSETS["12d"]) == 12
    assert set(SENSOR_SUBSETS["2d"]) < set(SENSOR_SUBSETS["8d"]) < set(SENSOR_SUBSETS["12d"])
    joints_12d = {name.rsplit("_", 1)[0] for name in SENSOR_SUBSETS["12d"]}
    assert joints_12d == {"elbow", "wrist_rotation", "wrist_flexion"}
    assert all(name in SIGNALS for name in SENSOR_SUBSETS["12d"])
