import mujoco
import pandas as pd

from bento_gym.bench import simulation
from bento_gym.envs import sorting
from bento_gym.recording import record_stream


def test_timed_physics_times_mj_step_without_changing_the_stream():
    plain = record_stream(3, 1)
    with simulation._timed_physics() as physics:
        timed = record_stream(3, 1)
        assert sorting.mujoco is physics
    assert sorting.mujoco is mujoco
    pd.testing.assert_frame_equal(timed, plain, check_exact=True)
    assert physics.seconds > 0.0


def test_report_names_the_outside_share():
    run = {"seed": 0, "simulated_s": 10.0, "wall_s": 0.1, "x": 100.0, "mj_step_s": 0.09}
    run.update(outside_share=0.1, outside_us_per_step=5.0)
    result = {"repeats": 1, "n_trials": 1, "runs": [run], "speed_x": 100.0, "target_x": 100.0}
    result.update(outside_share=0.1, outside_target=0.15, physics_only_x=300.0)
    result.update(mj_step_per_s=90000.0, substeps=10)
    text = simulation.report(result)
    assert "outside mj_step 10.0% (goal <= 15%: met)" in text
