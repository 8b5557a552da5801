"""``safeplan bench planner``: its table, with the default planner under a time budget
(``--max-time``) beside RRT* given the same time. Timings are not asserted (a shared machine):
only that every row is printed with its status counts."""

from __future__ import annotations

import pytest

from safeplan.cli.bench import planner as bench


def test_the_table_has_the_budgeted_row_beside_the_others(capsys):
    argv = ["--runs", "2", "--ompl-factors", "0.01", "--max-time", "0.002"]
    assert bench.main(argv) == 0
    lines = capsys.readouterr().out.splitlines()
    for problem in ("hand-over from START", "hand-over, reversed start (Fig. 10)"):
        rows = [line for line in lines if line.startswith(problem)]
        labels = ["safeplan (safe) ", "safeplan (paper preset)", "safeplan (safe, 2 ms)"]
        for label in labels:
            (row,) = [r for r in rows if label in r]
            # Every run's status is counted: two runs in all.
            counts = [int(w.split("/")[1].rstrip(",")) for w in row.split() if "/" in w]
            assert counts == [2], row
        # The unbudgeted planners solve every run (deterministic); RRT* rows follow.
        assert "solved 2/2" in next(r for r in rows if labels[0] in r)
        assert "solved 2/2" in next(r for r in rows if labels[1] in r)
        assert sum("RRT*" in r or "OMPL" in r for r in rows) >= 1


def test_the_status_counts_read_most_frequent_first():
    assert bench._statuses(["solved"] * 3) == "solved 3/3"
    mixed = ["budget_exhausted", "solved", "solved"]
    assert bench._statuses(mixed) == "solved 2/3, budget_exhausted 1"


@pytest.mark.parametrize("bad", ["0", "-1", "nan", "x"])
def test_a_budget_that_is_not_a_positive_number_is_a_usage_error(bad, capsys):
    with pytest.raises(SystemExit) as e:
        bench.main(["--max-time", bad])
    assert e.value.code == 2
    assert "--max-time" in capsys.readouterr().err
