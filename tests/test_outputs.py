"""Issue 16, outputs: strict JSON, file modes from the umask, no temporary files left behind, and
output folders that a killed run leaves old or whole, never mixed. Each test is named after the
item it covers; the kills are made deterministic by a child process that waits, at a chosen
point of the write, until it is killed with SIGKILL."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from safeplan import atomic
from safeplan.cli import EXIT_OUTPUT, main

ROOT = Path(__file__).resolve().parents[1]
#: Longest wait for a child to reach its kill point [s] (ours).
WAIT = 60.0

EMPTY_SCENE = """
[robot]
builtin = "puma560"
[task]
[[task.segments]]
goal = { configuration = [0.3, 0.0, 0.0, 0.0, 0.0, 0.0] }
"""


def strict_json(path: Path):
    """Parses like a strict JSON parser: NaN, Infinity and -Infinity are not JSON."""

    def refuse(name: str):
        raise ValueError(f"{path.name}: {name} is not JSON")

    return json.loads(path.read_text(), parse_constant=refuse)


def temp_leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.rglob("*") if ".safeplan-" in p.name)


# ----- item 5: JSON outputs are strict JSON -----------------------------------------------------


def test_result_json_has_no_bare_nan_or_infinity_a_strict_parser_reads_every_json_output(
    tmp_path,
):
    scene = tmp_path / "empty.toml"
    # Nothing to measure (no floor either): obstacle distances are inf.
    scene.write_text(EMPTY_SCENE + "[floor]\nenabled = false\n")
    out = tmp_path / "plan"
    assert main(["plan", str(scene), "--out", str(out)]) == 0
    docs = {p.name: strict_json(p) for p in out.glob("*.json")}
    assert set(docs) == {"segment0.json", "task.json"}
    assert docs["segment0.json"]["min_obstacle_distance"] is None  # inf, written as null
    assert docs["segment0.json"]["min_clearance"] is None
    assert None in docs["segment0.json"]["metrics"]["obstacle_distance"]


def test_result_json_of_the_study_is_strict_json_when_statistics_are_nan(tmp_path):
    ratings = tmp_path / "r.csv"
    assert main(["study", "simulate", "--subjects", "6", "--seed", "2", "--out", str(ratings)]) == 0
    lines = ratings.read_text().splitlines()
    header = lines[0].split(",")
    col = header.index("anxiety")
    rows = [line.split(",") for line in lines[1:]]
    for row in rows:
        row[col] = "3"  # a constant response: Levene's W and p are NaN
    ratings.write_text("\n".join([lines[0], *(",".join(r) for r in rows)]) + "\n")
    out = tmp_path / "study"
    assert main(["study", str(ratings), "--out", str(out), "--no-plots"]) == 0
    doc = strict_json(out / "result.json")
    anxiety = next(r for r in doc["responses"] if r["response"] == "anxiety")
    assert anxiety["mixed"] is None


def test_write_json_maps_non_finite_floats_to_null():
    value = {"a": float("nan"), "b": [1.0, float("inf"), (-float("inf"), 2)], "c": "x"}
    assert atomic.finite_json(value) == {"a": None, "b": [1.0, None, [None, 2]], "c": "x"}


def test_write_json_writes_strict_json(tmp_path):
    path = atomic.write_json(tmp_path / "x.json", {"d": float("nan")})
    assert strict_json(path) == {"d": None}


# ----- item 6: file modes follow the umask ------------------------------------------------------


@pytest.mark.parametrize("umask", [0o022, 0o027, 0o077, 0o002])
def test_output_files_and_folders_follow_the_umask(tmp_path, umask):
    old = os.umask(umask)
    try:
        text = atomic.write_text(tmp_path / "a.txt", "a")
        png = atomic.write_with(tmp_path / "b.png", lambda tmp: Path(tmp).write_bytes(b"b"))
        with atomic.folder(tmp_path / "out") as d:
            atomic.write_text(d / "c.txt", "c")
    finally:
        os.umask(old)
    for path in (text, png, tmp_path / "out" / "c.txt"):
        assert path.stat().st_mode & 0o777 == 0o666 & ~umask, path
    assert (tmp_path / "out").stat().st_mode & 0o777 == 0o777 & ~umask


# ----- item 6: temporary files are removed on error and after a kill ----------------------------


def test_temp_files_are_removed_on_error(tmp_path):
    (tmp_path / "x.csv").write_text("old")

    def fails(tmp: str) -> None:
        Path(tmp).write_text("half")
        raise RuntimeError("writer failed")

    with pytest.raises(RuntimeError):
        atomic.write_with(tmp_path / "x.csv", fails)
    out = tmp_path / "out"
    out.mkdir()
    (out / "task.csv").write_text("old")
    with pytest.raises(RuntimeError), atomic.folder(out, owns=("task.csv",)) as d:
        atomic.write_text(d / "task.csv", "new")
        raise RuntimeError("command failed")
    assert (tmp_path / "x.csv").read_text() == "old"
    assert (out / "task.csv").read_text() == "old"
    assert temp_leftovers(tmp_path) == []


def test_an_unwritable_output_leaves_no_temp_file_and_names_the_target(tmp_path, capsys):
    blocker = tmp_path / "blocker"
    blocker.write_text("a file, not a folder")
    with pytest.raises(OSError) as info:
        atomic.write_text(blocker / "x.txt", "x")
    assert ".safeplan-" not in str(info.value)
    scene = tmp_path / "empty.toml"
    scene.write_text(EMPTY_SCENE)
    assert main(["plan", str(scene), "--out", str(blocker / "out")]) == EXIT_OUTPUT
    assert "Traceback" not in capsys.readouterr().err
    assert temp_leftovers(tmp_path) == []


CHILD = """
import os, sys, time, shutil
from pathlib import Path
from safeplan import atomic

where, sentinel, mode = Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3]

def stop_here():
    sentinel.write_text("ready")
    time.sleep(600)

if mode == "file":  # killed while a writer is writing its temporary file
    atomic.write_with(where / "x.png", lambda tmp: (Path(tmp).write_bytes(b"half"), stop_here()))
elif mode == "folder":  # killed half-way through writing a folder
    with atomic.folder(where / "out", owns=("*.txt",)) as d:
        atomic.write_text(d / "a.txt", "new a")
        stop_here()
        atomic.write_text(d / "b.txt", "new b")
elif mode == "swapped":  # killed after the new folder is in place, before the old is deleted
    real = shutil.rmtree
    def slow_rmtree(path, *args, **kwargs):
        stop_here()
    shutil.rmtree = slow_rmtree
    with atomic.folder(where / "out", owns=("*.txt",)) as d:
        atomic.write_text(d / "a.txt", "new a")
        atomic.write_text(d / "b.txt", "new b")
elif mode == "plan":  # `safeplan plan` killed after writing its first file
    from safeplan.cli import plan as plan_cli
    real = atomic.write_bytes
    def slow(path, data):
        out = real(path, data)
        stop_here()
        return out
    atomic.write_bytes = slow
    plan_cli.main([sys.argv[4], "--out", str(where / "out")])
"""


def kill_child_at_its_stop(tmp_path: Path, mode: str, *extra: str) -> None:
    """Runs CHILD in ``mode``; SIGKILLs it once it reaches ``stop_here``."""
    sentinel = tmp_path / "sentinel"
    cmd = [sys.executable, "-c", CHILD, str(tmp_path), str(sentinel), mode, *extra]
    child = subprocess.Popen(cmd, cwd=ROOT, stderr=subprocess.PIPE)
    deadline = time.monotonic() + WAIT
    while not sentinel.exists():
        if child.poll() is not None:
            raise AssertionError(child.stderr.read().decode())
        assert time.monotonic() < deadline, "the child never reached its kill point"
        time.sleep(0.02)
    os.kill(child.pid, signal.SIGKILL)
    child.wait()
    child.stderr.close()
    sentinel.unlink()


def old_folder(tmp_path: Path) -> Path:
    out = tmp_path / "out"
    out.mkdir()
    (out / "a.txt").write_text("old a")
    (out / "b.txt").write_text("old b")
    (out / "c.txt").write_text("old c")
    return out


def test_hidden_temp_files_left_by_a_kill_are_removed_on_the_next_run(tmp_path):
    kill_child_at_its_stop(tmp_path, "file")
    assert len(temp_leftovers(tmp_path)) == 1  # the kill left it
    atomic.write_text(tmp_path / "other.txt", "next run")
    assert temp_leftovers(tmp_path) == []
    assert not (tmp_path / "x.png").exists()


def test_temp_files_of_live_writers_are_left_alone(tmp_path):
    mine = tmp_path / f".x.csv.safeplan-tmp-{os.getpid()}-0123abcd.csv"
    mine.write_text("another thread is writing this")
    atomic.write_text(tmp_path / "y.csv", "y")
    assert mine.exists()


# ----- item 6: a killed re-run never leaves a folder that mixes new and old files --------------


def test_a_killed_rerun_that_had_not_finished_leaves_the_old_folder_intact(tmp_path):
    out = old_folder(tmp_path)
    kill_child_at_its_stop(tmp_path, "folder")
    assert {p.name: p.read_text() for p in out.iterdir()} == {
        "a.txt": "old a",
        "b.txt": "old b",
        "c.txt": "old c",
    }
    assert temp_leftovers(tmp_path)  # the kill left the half-written folder
    with atomic.folder(out, owns=("*.txt",)) as d:  # the next run cleans it up
        atomic.write_text(d / "a.txt", "next a")
    assert temp_leftovers(tmp_path) == []
    assert [p.name for p in out.iterdir()] == ["a.txt"]


def test_a_killed_rerun_that_had_swapped_its_folder_in_leaves_the_new_one_whole(tmp_path):
    out = old_folder(tmp_path)
    kill_child_at_its_stop(tmp_path, "swapped")
    assert {p.name: p.read_text() for p in out.iterdir()} == {"a.txt": "new a", "b.txt": "new b"}
    atomic.write_text(tmp_path / "other.txt", "next run")
    assert temp_leftovers(tmp_path) == []


def test_a_killed_plan_rerun_leaves_the_old_folder_intact(tmp_path):
    scene = tmp_path / "empty.toml"
    scene.write_text(EMPTY_SCENE)
    out = tmp_path / "out"
    assert main(["plan", str(scene), "--out", str(out)]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    (out / "segment1.csv").write_text("from a longer task, run earlier")
    before["segment1.csv"] = (out / "segment1.csv").read_bytes()
    kill_child_at_its_stop(tmp_path, "plan", str(scene))
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert main(["plan", str(scene), "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == [
        "segment0.csv",
        "segment0.json",
        "segment0_k0.5.csv",
        "task.csv",
        "task.json",
        "task_k0.5.csv",
    ]  # segment1.csv of the older run is gone with the old folder
    assert temp_leftovers(tmp_path) == []


def test_a_study_rerun_replaces_its_folder_whole(tmp_path):
    ratings = tmp_path / "r.csv"
    assert main(["study", "simulate", "--subjects", "6", "--seed", "2", "--out", str(ratings)]) == 0
    out = tmp_path / "study"
    assert main(["study", str(ratings), "--out", str(out), "--no-mixed"]) == 0
    assert (out / "calm.png").exists()
    args = ["study", str(ratings), "--out", str(out), "--no-mixed", "--responses", "anxiety"]
    assert main(args) == 0
    assert sorted(p.name for p in out.iterdir()) == [
        "anova.csv",
        "anxiety.png",
        "report.md",
        "result.json",
    ]


def test_without_an_atomic_exchange_the_folder_is_still_replaced_whole(tmp_path, monkeypatch):
    monkeypatch.setattr(atomic, "_exchange", lambda a, b: False)
    out = old_folder(tmp_path)
    with atomic.folder(out, owns=("*.txt",)) as d:
        atomic.write_text(d / "a.txt", "new a")
    assert {p.name: p.read_text() for p in out.iterdir()} == {"a.txt": "new a"}
    assert temp_leftovers(tmp_path) == []


def test_an_old_folder_whose_replacement_never_arrived_is_put_back(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    aside = tmp_path / f".out.safeplan-old-{dead.pid}-0123abcd"
    aside.mkdir()
    (aside / "a.txt").write_text("old a")
    atomic.clean_stale(tmp_path)
    assert (tmp_path / "out" / "a.txt").read_text() == "old a"
    assert temp_leftovers(tmp_path) == []


def test_a_folder_holding_files_the_command_does_not_write_is_not_replaced(tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "thesis.tex").write_text("months of work")
    with pytest.raises(FileExistsError, match="thesis.tex"), atomic.folder(out, owns=("*.csv",)):
        pass
    assert (out / "thesis.tex").exists()
    assert temp_leftovers(tmp_path) == []


def test_the_current_folder_is_not_replaced(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(FileExistsError, match="current folder"), atomic.folder("."):
        pass
    with pytest.raises(FileExistsError, match="current folder"), atomic.folder(tmp_path.parent):
        pass


def test_writes_from_several_threads_stay_whole_and_leave_no_temp_files(tmp_path):
    from concurrent.futures import ThreadPoolExecutor

    def write(i: int) -> None:
        atomic.write_text(tmp_path / f"own{i % 4}.txt", f"{i % 4}" * 10_000)
        atomic.write_text(tmp_path / "shared.txt", "s" * 10_000)

    with ThreadPoolExecutor(8) as pool:
        list(pool.map(write, range(64)))
    assert (tmp_path / "shared.txt").read_text() == "s" * 10_000
    for k in range(4):
        assert (tmp_path / f"own{k}.txt").read_text() == f"{k}" * 10_000
    assert temp_leftovers(tmp_path) == []
