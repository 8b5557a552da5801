"""What ``safeplan run`` reports of an episode and how the safety module measures it: the ISO
margin with the engine's effective mass (and its fallback), one rule for the skull and face,
the danger from the engine, the step timed inside the engine, the episode's animation and
report page (whole or nothing), the comparison as a report section, and episodes on a local
Ray with the answers of the local processes."""

from __future__ import annotations

import base64
import html as html_lib
import inspect
import io
import json
import re
import shutil
import subprocess

import numpy as np
import pytest

from safeplan import iso
from safeplan.data import scene_path
from safeplan.online.compare import _plan
from safeplan.online.motion import scripted_motion
from safeplan.online.safety import SafetyModule, SafetySettings
from safeplan.online.separation import person_distance


@pytest.fixture(scope="module")
def handover():
    return _plan("planar_handover")


def _module(plan, settings=None, steps=120):
    sf = plan.scene_file
    stream = scripted_motion("reach", sf.scene.humans[0], seed=1, duration=steps * 0.01 + 1)
    prims, _ = stream.at(np.arange(steps) * 0.01)
    safety = SafetyModule(sf.scene, sf.cost, settings)
    safety.set_motion(prims)
    return safety, prims


# ----- the ISO margin --------------------------------------------------------------------------


def test_every_head_contact_default_is_the_one_rule():
    defaults = [
        inspect.signature(f).parameters["allow_head_contact"].default
        for f in (iso.transient_force, iso.permissible_speed, iso.margins, iso.iso_time)
    ]
    defaults += [iso.timing.DEFAULT_OPTIONS["allow_head_contact"]]
    defaults += [SafetySettings().allow_head_contact]
    assert defaults == [iso.ALLOW_HEAD_CONTACT] * len(defaults)
    head = iso.load_body_model().region("head")
    assert float(iso.permissible_speed(head, 10.0)) > 0  # held to its quasi-static force
    assert float(iso.permissible_speed(head, 10.0, allow_head_contact=False)) == 0.0


def test_the_online_head_margin_follows_the_rule(handover):
    on, _ = _module(handover)
    off, _ = _module(handover, SafetySettings(allow_head_contact=False))
    head = iso.load_body_model().region("head")
    assert on.v_max("head", 8.0) == pytest.approx(float(iso.permissible_speed(head, 8.0)))
    assert off.v_max("head", 8.0) == 0.0


def _nearest_point(prims, i, primitive, centre):
    """The nearest point of capsule ``primitive`` of frame i to ``centre`` (numpy)."""
    c = prims.capsules[i, primitive]
    a, b = c[:3], c[3:6]
    ab = b - a
    u = 0.0 if ab @ ab < 1e-18 else float(np.clip((centre - a) @ ab / (ab @ ab), 0, 1))
    return a + u * ab


def test_iso_margin_uses_the_effective_mass_at_the_nearest_ball_toward_the_person(handover):
    safety, prims = _module(handover)
    robot, core = handover.scene_file.scene.robot, safety.static.core
    body = iso.load_body_model()
    rng = np.random.default_rng(3)
    path = np.vstack(handover.paths)
    checked = 0
    for i in range(0, 120, 6):
        q = path[rng.integers(len(path))]
        d, ball, p, v_r, _, _, _, _, m_r = safety.stepper.step(list(q), i, 0.01)
        if p < 0 or p >= len(prims.capsule_regions):
            continue
        balls, links = core.link_spheres(q, safety.level)
        centre, link = np.asarray(balls)[ball, :3], int(links[ball])
        pose = robot.forward_kinematics(q)[link + 1]
        local = np.linalg.solve(pose, [*centre, 1.0])[:3]
        u = _nearest_point(prims, i, p, centre) - centre
        want = float(robot.effective_mass(q, link + 1, local, u / np.linalg.norm(u)))
        assert m_r == pytest.approx(want, rel=1e-9)
        region = prims.capsule_regions[p]
        v_max = float(iso.permissible_speed(body.region(region), want))
        assert safety.v_max(region, m_r) == pytest.approx(v_max, rel=1e-12)
        checked += 1
    assert checked >= 5


def test_iso_mode_and_missing_effective_mass_use_half_the_robot_mass(handover):
    safety, _ = _module(handover, SafetySettings(robot_mass="iso", payload=0.5))
    m = iso.iso_robot_mass(handover.scene_file.scene.robot.total_mass, 0.5)
    hand = iso.load_body_model().region("right_hand")
    want = float(iso.permissible_speed(hand, m))
    assert safety.v_max("right_hand", 123.0) == pytest.approx(want, rel=1e-12)
    effective, _ = _module(handover, SafetySettings(payload=0.5))
    assert effective.v_max("right_hand", None) == pytest.approx(want, rel=1e-12)
    assert effective.v_max("right_hand", 123.0) != pytest.approx(want)


def test_an_unknown_robot_mass_mode_is_refused_naming_it(handover):
    from safeplan.errors import InputError

    with pytest.raises(InputError, match="robot_mass") as info:
        _module(handover, SafetySettings(robot_mass="half"))
    assert info.value.field == "robot_mass"


def test_step_danger_is_the_engines_and_the_distance_numpys(handover):
    safety, prims = _module(handover)
    path = np.vstack(handover.paths)
    for i, q in zip(range(0, 120, 10), path[:: max(1, len(path) // 12)], strict=False):
        a = safety.assess(q, i, 0.01, 0.2, 0.5)
        assert a.danger == pytest.approx(safety.danger(q, prims.com[i]), rel=1e-12)
        ref = person_distance(safety.balls(q), prims.capsules[i], prims.boxes[i])
        assert a.distance == pytest.approx(ref[0], abs=1e-9)


# ----- the episode's report and animation ------------------------------------------------------

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def _doc_of(page: str) -> dict:
    m = re.search(r'<script type="application/json" id="safeplan-data">(.*?)</script>', page, re.S)
    assert m is not None
    return json.loads(m[1])


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory):
    from safeplan.cli import main

    out = tmp_path_factory.mktemp("run") / "walk"
    scene = str(scene_path("planar_handover"))
    assert main(["run", scene, "--motion", "walk_past", "--seed", "2", "--out", str(out)]) == 0
    return out


def test_run_writes_the_log_the_animation_and_the_report(run_folder):
    from safeplan.cli.run import OUTPUTS

    names = {p.name for p in run_folder.iterdir()}
    assert {"log.csv", "summary.json", "motion.csv", "report.html", "episode.png",
            "animation.html"} <= names  # fmt: skip
    assert all(any(p.match(g) for g in OUTPUTS) for p in run_folder.iterdir())
    report = (run_folder / "report.html").read_text()
    summary = json.loads((run_folder / "summary.json").read_text())
    assert 'id="episode-summary"' in report and 'id="episode-actions"' in report
    assert 'src="episode.png"' in report and 'src="animation.html"' in report
    assert f"<td>{summary['protective_stops']}</td>" in report
    assert (run_folder / "episode.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_animation_holds_the_executed_poses_and_the_moving_person(run_folder):
    from safeplan.online.motion import read_motion
    from safeplan.viewer.document import _poses
    from safeplan.viewer.episode import sample_indices

    sf = _plan("planar_handover").scene_file
    doc = _doc_of((run_folder / "animation.html").read_text())
    log = np.loadtxt(run_folder / "log.csv", delimiter=",", skiprows=1, usecols=range(4))
    t, q = log[:, 0], log[:, 1:4]
    pick = sample_indices(t)
    (entry,) = doc["plans"]
    assert entry["t"] == pytest.approx(t[pick] - t[0], abs=1e-3)
    np.testing.assert_allclose(entry["poses"], _poses(sf.scene.robot, q[pick]), atol=2e-4)
    assert not any(o["kind"] == "person" for o in doc["objects"])  # the static person is out
    prims, _ = read_motion(run_folder / "motion.csv").at(t[pick])
    n_c, n_b = doc["moving"]["capsules"], doc["moving"]["boxes"]
    people = np.array(entry["people"])
    assert people.shape == (len(pick), 7 * n_c + 15 * n_b)
    np.testing.assert_allclose(people[:, : 7 * n_c], prims.capsules.reshape(len(pick), -1),
                               atol=2e-4)  # fmt: skip
    assert np.ptp(people[:, 0]) > 0.1  # the person walks
    assert len(entry["actions"]) == len(pick) and entry["actions"][0] in ("follow", "stop")


def test_a_failing_report_leaves_the_earlier_folder_as_it_was(run_folder, tmp_path, monkeypatch):
    import safeplan.report.episode as report
    from safeplan.cli import main

    out = tmp_path / "copy"
    shutil.copytree(run_folder, out)
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    def broken(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(report, "episode_plot", broken)
    scene = str(scene_path("planar_handover"))
    assert main(["run", scene, "--motion", "reach", "--out", str(out)]) == 3
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert [p.name for p in tmp_path.iterdir()] == ["copy"]  # no temporary left


def test_action_spells_cover_the_steps_in_runs():
    from safeplan.report.episode import action_rows, action_spells

    t = np.arange(6) * 0.01
    acts = ["follow", "follow", "stop", "stop", "follow", "deviate"]
    spells = action_spells(t, acts)
    assert [a for a, _, _ in spells] == ["follow", "stop", "follow", "deviate"]
    assert spells[1][1:] == pytest.approx((0.02, 0.04))
    rows = {r["action"]: r for r in action_rows(t, acts)}
    assert rows["follow"]["spells"] == 2 and rows["follow"]["time [s]"] == pytest.approx(0.03)
    assert sum(r["time [s]"] for r in rows.values()) == pytest.approx(0.06)


def _png(url: str) -> np.ndarray:
    from PIL import Image

    data = base64.b64decode(url.split(",", 1)[1])
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"), dtype=int)


@pytest.mark.skipif(CHROMIUM is None, reason="needs chromium (headless) to run the page")
def test_in_headless_chromium_the_person_moves_with_the_slider(run_folder):
    page = run_folder / "animation.html"
    cmd = [
        CHROMIUM, "--headless=new", "--no-sandbox", "--use-angle=swiftshader",
        "--enable-unsafe-swiftshader", "--disable-extensions", "--window-size=900,600",
        "--dump-dom", f"{page.as_uri()}#probe=1",
    ]  # fmt: skip
    dom = subprocess.run(cmd, capture_output=True, text=True, timeout=120).stdout
    status = re.search(r'<p id="status"[^>]*>(.*?)</p>', dom, re.S)
    assert status is not None and status[1] == "ready", html_lib.unescape(dom[-2000:])
    probe = re.search(r'<pre id="probe"[^>]*>(.*?)</pre>', dom, re.S)[1]
    shots = json.loads(html_lib.unescape(probe))
    end, start = _png(shots["hidden"]), _png(shots["hiddenStart"])  # the robot hidden
    assert (np.abs(end - start).sum(-1) > 30).mean() > 0.01  # the person moved


# ----- the benchmark: the step in the engine, the comparison as a report section --------------


def test_engine_loop_times_every_step_and_leaves_the_stepper_usable(handover):
    safety, prims = _module(handover)
    path = np.vstack(handover.paths)
    ns = safety.stepper.time_steps(path, 300, 0.01)
    assert len(ns) == 300 and min(ns) > 0
    safety.stepper.reset()
    d = safety.stepper.step(list(path[0]), 0, 0.01)[0]
    ref = person_distance(safety.balls(path[0]), prims.capsules[0], prims.boxes[0])[0]
    assert d == pytest.approx(ref, abs=1e-9)
    with pytest.raises(Exception, match="qs"):
        safety.stepper.time_steps(np.zeros((2, 5)), 10, 0.01)


def test_bench_online_step_prints_the_engine_beside_python_and_numpy(tmp_path, capsys):
    from safeplan.cli import main

    out = tmp_path / "bench"
    argv = ["bench", "online", "--step", "--scenes", "planar_handover", "--report", str(out)]
    assert main(argv) == 0
    text = capsys.readouterr().out
    head = next(line for line in text.splitlines() if line.startswith("scene"))
    assert "engine loop" in head and "Python call" in head and "numpy" in head
    row = next(line for line in text.splitlines() if line.startswith("planar_handover"))
    loop, _, call, _, peer, _ = map(float, row.split()[1:])
    assert 0 < loop and 0 < call and 0 < peer
    results = json.loads((out / "results.json").read_text())
    assert results["steps"][0]["scene"] == "planar_handover" and results["comparison"] == []
    assert 'id="online-step"' in (out / "report.html").read_text()


@pytest.fixture(scope="module")
def small_comparison():
    from safeplan.online.compare import compare

    return compare(1, workers=2, backend="process", scenes=("planar_handover",),
                   motions=("reach",))  # fmt: skip


def test_the_comparison_is_a_report_section_with_a_row_per_executive(small_comparison):
    from safeplan.online.compare import table
    from safeplan.online.executive import EXECUTIVES
    from safeplan.report.episode import comparison_section

    rows = table(small_comparison)
    section = comparison_section(rows, "3 episodes")
    assert section.count("<tr>") == 1 + len(EXECUTIVES)
    for r in rows:
        assert f'<td class="l">{r["executive"]}</td>' in section
        assert f'<td class="l">{r["completed"]:.0%}</td>' in section


def test_a_local_ray_runs_the_episodes_with_the_answers_of_local_processes(small_comparison):
    ray = pytest.importorskip("ray")
    from safeplan.online.compare import compare

    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False)
    try:
        got = compare(1, workers=2, backend="ray", scenes=("planar_handover",),
                      motions=("reach",))  # fmt: skip
    finally:
        ray.shutdown()
    assert got == small_comparison
