"""Every number a command takes is checked where it is parsed: a bad value is a one-line usage
error naming the option and the value (exit status 2), never a traceback from inside a run."""

from __future__ import annotations

import pytest

from safeplan.cli import main

BAD = [
    (["bench", "planner", "--runs", "0"], "--runs", "0"),
    (["bench", "planner", "--ompl-factors", "1,x"], "--ompl-factors", "'x'"),
    (["bench", "planner", "--ompl-factors", "1,-2"], "--ompl-factors", "-2"),
    (["bench", "distance", "--n", "0"], "--n", "0"),
    (["bench", "distance", "--repeats", "-1"], "--repeats", "-1"),
    (["bench", "calls", "--runs", "0"], "--runs", "0"),
    (["bench", "kinematics", "--reps", "0"], "--reps", "0"),
    (["bench", "kinematics", "--singles", "many"], "--singles", "'many'"),
    (["bench", "dynamics", "--batch", "0"], "--batch", "0"),
    (["bench", "dynamics", "--chunk", "-5"], "--chunk", "-5"),
    (["bench", "mbm", "--max-time", "-1"], "--max-time", "-1"),
    (["bench", "mbm", "--max-time", "inf"], "--max-time", "inf"),
    (["bench", "mbm", "--problems", "101"], "--problems", "101"),
    (["bench", "mbm", "--levels", "0"], "--levels", "0"),
    (["bench", "mbm", "--seed", "-1"], "--seed", "-1"),
    (["bench", "mbm", "--families", "kitchen"], "--families", "'kitchen'"),
    (["bench", "trajectory", "--seed", "-3"], "--seed", "-3"),
    (["bench", "trajectory", "--cases", "0"], "--cases", "0"),
    (["bench", "online", "--workers", "0"], "--workers", "0"),
    (["bench", "online", "--seeds", "1.5"], "--seeds", "'1.5'"),
    (["bench", "safety", "--rrt-factor", "0"], "--rrt-factor", "0"),
    (["bench", "safety", "--max-time", "nan"], "--max-time", "nan"),
    (["bench", "safety", "--n", "0"], "--n", "0"),
    (["run", "scene.toml", "--seed", "-1", "--out", "x"], "--seed", "-1"),
]


@pytest.mark.parametrize("argv,option,value", BAD, ids=[" ".join(a) for a, _, _ in BAD])
def test_a_bad_number_is_a_usage_error_naming_the_option_and_the_value(argv, option, value, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    last = err.strip().splitlines()[-1]
    assert f"error: argument {option}: " in last, last
    assert value in last, last
