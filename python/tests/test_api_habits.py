"""The Python API as a newcomer meets it: columns in dir(result), submodules as attributes, a clear
error for a controller that returns no (u, state) pair, a stop time as the grid has it, and no
numpy warning from a study whose runs diverge."""

import subprocess
import sys
import warnings

import pytest

import flexarm


def test_dir_of_a_result_shows_its_columns():
    r = flexarm.simulate(sim__t_final=0.05)
    names = dir(r)
    assert {"t", "q", "theta", "J_hat", "b_hat", "error", "deflection", "summary", "plot"} <= set(names)


def test_submodules_are_attributes_without_importing_them():
    code = "import flexarm; print(flexarm.analysis.__name__, flexarm.study.__name__, 'sweep' in dir(flexarm))"
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert p.returncode == 0 and p.stdout.split() == ["flexarm.analysis", "flexarm.study", "True"], p.stderr
    with pytest.raises(AttributeError, match="no attribute 'analysys'"):
        flexarm.analysys


@pytest.mark.parametrize("returned", [1.0, (1.0,), None, [1.0, None, 2]])
def test_a_controller_that_returns_no_pair_is_told_what_to_return(returned):
    sc = flexarm.load_scenario(None, {"controller.sample_period": 1e-3, "sim.t_final": 0.01})
    with pytest.raises(TypeError, match=r"must return \(u, state\)"):
        flexarm.simulate(sc, controller=lambda t, m, r, s: returned)
    assert flexarm.simulate(sc, controller=lambda t, m, r, s: (0.0, s)).summary.status == "ok"  # a pair runs


def test_the_stop_message_gives_the_time_as_the_grid_has_it(tmp_path):
    p = subprocess.run([sys.executable, "-m", "flexarm", "run", "--set", "limits.max_deflection=0.06", "--no-plots",
                        "--out", "o"], capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 3
    assert "run stopped at t = 0.032 s: deflection_limit" in p.stderr, p.stderr  # not 0.032000000000000001


def test_a_study_with_diverging_runs_warns_nothing():
    from flexarm.study import _rms

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert _rms([1e200, 1e200]) == float("inf")


def test_study_motor_inertia_prints_no_runtime_warning(tmp_path):
    p = subprocess.run([sys.executable, "-W", "default", "-m", "flexarm", "study", "motor_inertia"], capture_output=True,
                       text=True, cwd=tmp_path)
    assert p.returncode == 0 and "Warning" not in p.stderr, p.stderr
