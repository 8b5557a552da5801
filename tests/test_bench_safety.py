"""``safeplan bench safety`` (issue 12, item 1): the scene generator is a function of (seed,
index) and draws valid scenes; the dense re-measure agrees with Pinocchio and with a
sample-by-sample brute force; a small fixed set runs through the local pool and through a
local Ray with the same answers; bad input names its option; --out is whole or nothing."""

from __future__ import annotations

import json

import numpy as np
import pinocchio as pin
import pytest
from test_dynamics import pinocchio_from_chain
from test_kinematics import _panda_urdf_without_fingers, _pin_mass_properties

import safeplan as sp
from safeplan.benchmark import measure, runner, scenes, table
from safeplan.cli import EXIT_INTERRUPTED, EXIT_USAGE, main

#: The small fixed set: scenes of seed 11 on which no planner ends on its 10 s time budget,
#: so that the set runs in seconds: two PUMA560, three CRS A465, one Panda (the no-danger
#: search ends on its time budget on this seed's other Panda scenes up to 10, issue 12).
SEED = 11
FIXED = (0, 1, 2, 4, 9, 10)
#: The two (fast) scenes of the set a local Ray runs.
RAY_SCENES = (9, 10)
PLANNERS = ("safe", "no_danger", "potential_field")
#: Share of the fixed set on which the safe plan's mean danger is at most the no-danger
#: plan's. The current planner meets 5 of 6 here (77-81 % over 60 scenes in issue 12); the
#: issue's target is 95 %.
SAFE_MEAN_NOT_ABOVE = 4 / 6


def _bench_scenes(seed: int, indices) -> list[scenes.BenchScene]:
    return [scenes.generate(seed, k) for k in indices]


@pytest.fixture(scope="module")
def pool_results() -> list[dict]:
    return runner.run_local(SEED, FIXED, PLANNERS, workers=2)


# ----- the generator -------------------------------------------------------------------------


def test_a_scene_is_a_function_of_its_seed_and_index_alone():
    a, b = scenes.generate(5, 4), scenes.generate(5, 4)
    scenes.generate(5, 0)  # drawing another scene in between changes nothing
    c = scenes.generate(5, 4)
    for x in (b, c):
        assert x.describe() == a.describe()
        np.testing.assert_array_equal(x.scene.humans[0].com, a.scene.humans[0].com)
        np.testing.assert_array_equal(x.goal_configuration, a.goal_configuration)
    assert scenes.generate(6, 4).describe() != a.describe()


def test_scene_k_uses_robot_k_mod_3():
    assert [scenes.robot_of(k) for k in range(4)] == ["puma560", "crs_a465", "panda", "puma560"]


def _point_box_distance(p: np.ndarray, box: sp.Box) -> float:
    local = box.rotation.T @ (p - box.center)
    return float(np.linalg.norm(np.maximum(np.abs(local) - box.size / 2, 0.0)))


def _person_points(person: sp.Human) -> list[tuple[np.ndarray, float]]:
    """Points of the person's primitives with the radius around them (a box: its corners)."""
    out = []
    for prims in person.regions.values():
        for p in prims:
            if isinstance(p, sp.Sphere):
                out.append((p.center, p.radius))
            elif isinstance(p, sp.Capsule):
                out += [(p.a + t * (p.b - p.a), p.radius) for t in np.linspace(0, 1, 9)]
            else:
                signs = np.array(np.meshgrid(*[[-0.5, 0, 0.5]] * 3)).reshape(3, -1).T
                out += [(p.center + p.rotation @ (s * p.size), 0.0) for s in signs]
    return out


@pytest.mark.parametrize("index", range(9))
def test_generated_scenes_are_valid(index):
    b = scenes.generate(3, index)
    r, scene = b.scene.robot, b.scene
    lo, hi = np.asarray(r.limits["lower"]), np.asarray(r.limits["upper"])
    assert np.all((b.start >= lo) & (b.start <= hi))
    assert float(scene.distance(b.start).distance) >= scenes.START_MARGIN
    assert float(scene.distance_brute_force(b.start).distance) >= scenes.START_MARGIN
    assert float(scene.self_distance(b.start).distance) >= scenes.SELF_MARGIN
    person = scene.humans[0]
    assert scenes.DISTANCE[0] <= np.linalg.norm(person.point("pelvis")[:2]) <= scenes.DISTANCE[1]
    tables = [o.shapes[0] for o in scene.obstacles if o.name.startswith("obstacle")]
    assert len(tables) == b.obstacles <= scenes.OBSTACLES[1]
    for box in tables:
        for p, radius in _person_points(person):
            assert _point_box_distance(p, box) > radius, (index, box)
        assert _point_box_distance(np.zeros(3), box) > 0  # not holding the base
    # The goal looks reachable: a configuration within the limits puts the tool on it clear
    # of everything (the target left out), and it lies within the arm's reach.
    q = b.goal_configuration
    assert np.all((q >= lo) & (q <= hi))
    assert np.linalg.norm(r.tool_position(q) - b.goal) < sp.PlannerSettings().goal_tolerance
    assert not bool(scene.distance(q, b.target).collision)
    if b.interactive:
        np.testing.assert_allclose(b.goal, person.hand_position("right"))
        assert b.target == "right_hand"
    assert np.linalg.norm(r.tool_position(b.start) - b.goal) >= scenes.START_GOAL


# ----- the dense re-measure ------------------------------------------------------------------


def _pinocchio_models():
    urdf = pin.buildModelFromXML(_panda_urdf_without_fingers())
    return [
        ("puma560", pinocchio_from_chain(sp.robots.puma560())),
        ("crs_a465", pinocchio_from_chain(sp.robots.crs_a465())),
        ("panda", urdf),
    ]


@pytest.mark.parametrize("name,model", _pinocchio_models(), ids=["puma560", "crs_a465", "panda"])
def test_the_measured_inertia_and_com_agree_with_pinocchio(name, model):
    robot = scenes.robot(name)
    data = model.createData()
    qs = np.random.default_rng(4).uniform(
        robot.limits["lower"], robot.limits["upper"], (25, robot.dof)
    )
    com = robot.center_of_mass(qs)
    i_s = measure.inertia(robot, qs)
    for k, q in enumerate(qs):
        _, c, about_origin = _pin_mass_properties(model, data, q)
        np.testing.assert_allclose(com[k], c, atol=1e-9)
        if robot.inertia_measure == "sagittal":
            pin.framesForwardKinematics(model, data, q)
            v = data.oMf[model.getFrameId("link1")].rotation[:, 2]  # eq. 1's normal
            expected = v @ about_origin @ v
        else:
            expected = np.linalg.eigvalsh(about_origin)[-1]
        assert i_s[k] == pytest.approx(expected, abs=1e-9)
    # ... and the engine's own measure, the one the planners use
    np.testing.assert_allclose(i_s, robot.scalar_inertia(qs), atol=1e-12)


def test_densify_steps_at_most_the_step_and_keeps_the_waypoints():
    path = np.array([[0.0, 0.0, 0.0], [0.3, -0.05, 0.0], [0.3, -0.05, 0.0], [0.31, 0.2, 0.1]])
    qs, where = measure.densify(path)
    assert np.abs(np.diff(qs, axis=0)).max() <= measure.STEP + 1e-12
    np.testing.assert_array_equal(qs[where], path)


def _brute_force(bench, path) -> dict:
    """The same measures sample by sample: one-configuration calls, the brute-force distance."""
    qs, _ = measure.densify(path)
    robot, human = bench.scene.robot, bench.scene.humans[0]
    cost, i_max = sp.CostSettings(), measure.max_inertia(robot)
    danger, clearance = [], []
    for q in qs:
        mp = robot.mass_properties(q)
        d = float(np.linalg.norm(mp.com - human.com))
        f_cm = 0.0 if d > cost.max_distance else (1 / d - 1 / cost.max_distance) ** 2
        k = (cost.min_distance * cost.max_distance / (cost.min_distance - cost.max_distance)) ** 2
        danger.append(float(robot.scalar_inertia(q)) / i_max * k * f_cm)
        clearance.append(float(bench.scene.distance_brute_force(q, bench.target).distance))
    return {"max_danger": max(danger), "mean": np.mean(danger), "clear": min(clearance)}


@pytest.mark.parametrize("index", [0, 1, 2])
def test_the_dense_measure_agrees_with_a_brute_force_loop_and_the_planner(index):
    bench = scenes.generate(SEED, index)
    res = sp.SafePlanner().plan(
        bench.scene, bench.start, bench.goal, interactive=bench.interactive, target=bench.target
    )
    dense = measure.dense_measure(bench, res.path, reported=res.metrics["danger"])
    brute = _brute_force(bench, res.path)
    assert dense.max_danger == pytest.approx(brute["max_danger"], rel=1e-9)
    assert dense.mean_danger == pytest.approx(brute["mean"], rel=1e-9)
    assert dense.min_clearance == pytest.approx(brute["clear"], abs=1e-9)
    assert dense.danger_waypoint_error < 1e-9  # the planner's waypoint danger, recomputed
    assert dense.max_danger >= float(np.max(res.metrics["danger"])) - 1e-12


def test_the_iso_criterion_of_a_path_is_iso_danger_at_its_samples_one_at_a_time():
    from safeplan.iso import iso_danger

    bench = scenes.generate(SEED, 1)
    res = sp.SafePlanner().plan(
        bench.scene, bench.start, bench.goal, interactive=bench.interactive, target=bench.target
    )
    qs, _ = measure.densify(res.path)
    danger = measure.danger_product(
        measure.inertia(bench.scene.robot, qs),
        np.linalg.norm(
            bench.scene.robot.center_of_mass(qs).reshape(-1, 3) - bench.scene.humans[0].com, axis=1
        ),
        measure.max_inertia(bench.scene.robot),
        sp.CostSettings(),
    )
    high, mean, r = measure.iso_along(bench, qs, danger)
    rows = np.unique(
        np.append(
            np.linspace(0, len(qs) - 1, min(len(qs), measure.ISO_SAMPLES)).round().astype(int),
            int(np.argmax(danger)),
        )
    )
    alone = np.array([float(iso_danger(bench.scene, qs[k]).value[0]) for k in rows])
    assert high == pytest.approx(alone.max(), rel=1e-12)
    assert mean == pytest.approx(alone.mean(), rel=1e-12)
    assert r is None or (
        -1.0 <= r <= 1.0 and r == pytest.approx(np.corrcoef(alone, danger[rows])[0, 1])
    )
    dense = measure.dense_measure(bench, res.path)
    assert (dense.iso_max_danger, dense.iso_mean_danger) == (high, mean)


# ----- the runners ---------------------------------------------------------------------------


def _deterministic(results: list[dict]) -> list[dict]:
    """The results without the wall times."""
    out = json.loads(json.dumps(results))
    for r in out:
        for run in r.get("runs", {}).values():
            run.pop("seconds")
    return out


def test_the_fixed_set_through_the_local_pool(pool_results):
    by = {r["index"]: r["runs"] for r in pool_results}
    assert sorted(by) == sorted(FIXED)
    for runs in by.values():
        assert runs["safe"]["status"] == "solved"
        for name, run in runs.items():
            if "dense" in run:
                assert not run["dense"]["collision"], name
                assert not run["dense"]["outside_limits"], name
    pairs = table.summary(pool_results, PLANNERS)["pairs"]
    safe = next(p for p in pairs if p["planner"] == "safe" and p["reference"] == "no_danger")
    assert safe["scenes"] >= 4
    assert safe["mean_lower_equal"] >= SAFE_MEAN_NOT_ABOVE


def test_a_scene_alone_gives_what_it_gave_in_the_pool(pool_results):
    alone = runner.run_scene(SEED, FIXED[2], PLANNERS)
    assert _deterministic([alone]) == _deterministic([pool_results[2]])


def test_a_local_ray_runs_the_same_scenes_with_the_same_answers(pool_results):
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False)
    try:
        got = runner.run_ray(SEED, RAY_SCENES, PLANNERS, "local")
    finally:
        ray.shutdown()
    expected = [r for r in pool_results if r["index"] in RAY_SCENES]
    assert _deterministic(got) == _deterministic(expected)


# ----- the command ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    "option,value,shown",
    [
        ("--n", "many", "'many' is not a whole number"),
        ("--n", "0", "0 is out of range"),
        ("--seed", "-1", "-1 is out of range"),
        ("--seed", "1.5", "'1.5' is not a whole number"),
        ("--planners", "safe,rrt", "unknown planner 'rrt'"),
        ("--planners", "safe,safe", "'safe,safe' names a planner twice"),
        ("--only", "3,x", "'x' is not a whole number"),
        ("--workers", "0", "0 is out of range"),
        ("--rrt-factor", "nan", "nan must be finite"),
        ("--max-time", "0", "0.0 must be finite and > 0"),
    ],
)
def test_bad_input_is_a_usage_error_naming_the_option(capsys, option, value, shown):
    with pytest.raises(SystemExit) as info:
        main(["bench", "safety", option, value])
    assert info.value.code == EXIT_USAGE
    err = capsys.readouterr().err
    assert f"argument {option}: {shown}" in err


def test_out_is_written_whole(tmp_path, capsys):
    out = tmp_path / "bench"
    argv = ["--only", "2", "--seed", str(SEED), "--planners", "potential_field"]
    assert main(["bench", "safety", *argv, "--workers", "1", "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["results.json", "scenes.csv", "summary.txt"]
    doc = json.loads((out / "results.json").read_text())
    assert doc["seed"] == SEED and doc["indices"] == [2]
    assert doc["command"] == "safeplan bench safety " + " ".join([*argv, "--workers", "1",
                                                                  "--out", str(out)])  # fmt: skip
    printed = capsys.readouterr().out
    assert "command: safeplan bench safety" in printed and "generator" in printed


def test_an_interrupted_run_leaves_no_output(tmp_path, monkeypatch, capsys):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(runner, "run_local", interrupted)
    out = tmp_path / "bench"
    assert main(["bench", "safety", "--only", "0", "--out", str(out)]) == EXIT_INTERRUPTED
    assert not out.exists() and list(tmp_path.iterdir()) == []


# ----- the statistics ------------------------------------------------------------------------


def _synthetic(index: int, robot: str, safe: tuple, ref: tuple, ref_status="solved") -> dict:
    def run(values, status="solved"):
        mx, mean, length = values
        dense = {"max_danger": mx, "mean_danger": mean, "length": length}
        dense.update(collision=False, self_collision=False, outside_limits=False)
        dense.update(min_clearance=0.1, danger_waypoint_error=0.0)
        return {"status": status, "seconds": 0.1, "dense": dense}

    return {
        "index": index,
        "robot": robot,
        "scene": {"index": index, "robot": robot},
        "runs": {"safe": run(safe), "no_danger": run(ref, ref_status)},
    }


def test_ratios_and_shares_are_taken_on_the_scenes_both_solved():
    results = [
        _synthetic(0, "puma560", (0.5, 0.2, 2.0), (1.0, 0.4, 1.0)),
        _synthetic(1, "puma560", (0.0, 0.0, 1.0), (0.0, 0.0, 1.0)),  # both 0: ratio 1, a tie
        _synthetic(2, "panda", (0.9, 0.3, 1.0), (0.6, 0.3, 1.0)),
        _synthetic(3, "panda", (0.1, 0.1, 1.0), (9.0, 9.0, 1.0), ref_status="no_path"),
        {"index": 4, "robot": "panda", "skipped": "panda not available: test"},
    ]
    s = table.summary(results, ("safe", "no_danger"))
    (pair,) = s["pairs"]
    assert pair["scenes"] == 3
    assert pair["max_median"] == pytest.approx(1.0)  # ratios 0.5, 1, 1.5
    assert pair["max_lower"] == pytest.approx(1 / 3)
    assert pair["mean_lower_equal"] == pytest.approx(1.0)
    assert pair["length_median"] == pytest.approx(1.0)
    assert s["skipped"] == {"panda not available: test": 1}
    by = {t["target"]: t for t in s["targets"]}
    assert by["max danger / no_danger, worst scene"]["value"] == pytest.approx(1.5)
    assert by["max danger / no_danger, worst scene"]["met"] is False
    assert by["solved, share of scenes any planner solved"]["value"] == 1.0
    assert "issue 12's targets" in table.format_tables(s)


def test_a_robot_that_cannot_be_built_skips_its_scenes(monkeypatch):
    def missing(name):
        raise sp.ModelError("example-robot-data is not installed")

    monkeypatch.setattr(scenes, "robot", missing)
    got = runner.run_scene(SEED, 2, PLANNERS)
    assert got["skipped"].startswith("panda not available") and "runs" not in got


@pytest.mark.parametrize("option,value,package", [("--ray", "local", "ray"),
                                                  ("--planners", "rrtstar", "ompl")])  # fmt: skip
def test_a_missing_peer_package_is_a_usage_error_naming_the_option(
    monkeypatch, capsys, option, value, package
):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda n, *a: None if n == package else real(n, *a)
    )
    with pytest.raises(SystemExit) as info:
        main(["bench", "safety", "--only", "0", option, value])
    assert info.value.code == EXIT_USAGE
    assert f"argument {option}: " in capsys.readouterr().err
