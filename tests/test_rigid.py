"""Rigid-body worlds: meshes in OMPL.app's frame, .cfg files, SE2/SE3 validity, planning and pictures."""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import fcl
import numpy as np
import pytest
import trimesh

from kns_ompl.errors import ConfigError, ScenarioError
from kns_ompl.meshes import load_mesh
from kns_ompl.rigid_world import RigidWorld, interpolate, rotation_angle
from kns_ompl.scenario import load_scenario

_SPEC = importlib.util.spec_from_file_location(
    "make_problems", Path(__file__).resolve().parents[1] / "benchmarks" / "rigid" / "make_problems.py")
make_problems = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(make_problems)


@pytest.fixture(scope="module")
def problems(tmp_path_factory):
    out = tmp_path_factory.mktemp("rigid")
    # a wide window and a short bar: the benchmark's narrow window takes seconds to plan
    return {"SE2": make_problems.maze_planar(out), "SE3": make_problems.window_3d(out, window=1.5, bar=1.0)}


def densely_valid(cfg: Path, path: np.ndarray, step: float = 0.02) -> bool:
    """Independent check: FCL collision of the robot mesh with the world mesh at states <= ``step`` apart."""
    scenario = load_scenario(cfg)
    world = RigidWorld.from_scenario(scenario)
    robot = fcl.CollisionObject(scenario.robot.mesh.bvh())
    env = fcl.CollisionObject(scenario.obstacles[0].mesh.bvh())
    k = 2 if scenario.space == "SE2" else 3
    reach = float(np.linalg.norm(scenario.robot.mesh.vertices, axis=1).max())
    for a, b in zip(path[:-1], path[1:]):
        sweep = np.linalg.norm(b[:k] - a[:k]) + reach * rotation_angle(scenario.space, a, b)
        n = max(2, math.ceil(sweep / step) + 1)  # no robot point moves more than ``step`` between states
        for q in interpolate(scenario.space, a, b, np.linspace(0, 1, n)):
            rotation, translation = world.pose(q)
            robot.setTransform(fcl.Transform(rotation, translation))
            if fcl.collide(robot, env, fcl.CollisionRequest(), fcl.CollisionResult()):
                return False
    return True


# --- meshes and frames -------------------------------------------------------------------------
def test_up_axis_and_node_transforms(tmp_path):
    box = make_problems.box_mesh((1.0, 2.0, 3.0), (2.0, 4.0, 6.0))
    y_up = load_mesh(make_problems.write_dae(box, tmp_path / "y.dae"))
    assert np.allclose(y_up.bounds, [[1, 2, 3], [2, 4, 6]])
    z_up = load_mesh(make_problems.write_dae(box, tmp_path / "z.dae", up_axis="Z_UP"))
    assert np.allclose(z_up.bounds, [[1, 3, -4], [2, 6, -2]])  # (x, y, z) -> (x, z, -y)
    moved = trimesh.transformations.translation_matrix([10.0, 0.0, 0.0]) @ \
        trimesh.transformations.rotation_matrix(math.pi / 2, [0, 0, 1])
    node = load_mesh(make_problems.write_dae(box, tmp_path / "n.dae", matrix=moved))
    assert np.allclose(node.bounds, [[6, 1, 3], [8, 2, 6]])  # rotated 90 deg about z, then shifted
    both = load_mesh(make_problems.write_dae(box, tmp_path / "nz.dae", up_axis="Z_UP", matrix=moved))
    assert np.allclose(both.bounds, [[6, 3, -2], [8, 6, -1]])
    stl = tmp_path / "b.stl"
    box.export(stl)
    assert np.allclose(load_mesh(stl).bounds, [[1, 2, 3], [2, 4, 6]])
    assert np.allclose(load_mesh(stl).centred().vertex_mean, 0.0)


@pytest.mark.parametrize("content, needle", [(None, "cannot read the mesh file"), (b"", "the mesh file is empty"),
                                             (b"<COLLADA>garbage", "cannot read the mesh")])
def test_bad_mesh_files_name_the_file_and_field(tmp_path, content, needle):
    path = tmp_path / "robot.dae"
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(ScenarioError, match=needle) as err:
        load_mesh(path, "[problem].robot")
    assert str(path.name) in str(err.value) and "[problem].robot" in str(err.value)


# --- .cfg files ------------------------------------------------------------------------------------
def test_cfg_reader(problems):
    se2, se3 = load_scenario(problems["SE2"]), load_scenario(problems["SE3"])
    assert se2.space == "SE2" and se2.start.tolist() == [-7.0, -7.0, 0.0]
    assert se2.bounds.tolist() == [[-10.0, -10.0], [10.0, 10.0]]
    assert se2.benchmark == {"time_limit": 10.0, "mem_limit": 1000.0, "run_count": 5}
    assert [p for p, _ in se2.planners] == ["rrtconnect", "prm", "bitstar"]
    assert se3.space == "SE3" and np.allclose(se3.goal[3:], [0, math.sin(math.pi / 4), 0, math.cos(math.pi / 4)])
    assert np.allclose(se2.robot.mesh.vertex_mean, 0.0)  # OMPL.app's robot reference point


def test_cfg_planner_instances_and_unsupported_planners(tmp_path, problems):
    text = problems["SE2"].read_text().split("[planner]")[0]
    cfg = tmp_path / "p.cfg"
    for mesh in ("maze_env.dae", "car_robot.stl"):
        (tmp_path / mesh).write_bytes((problems["SE2"].parent / mesh).read_bytes())
    cfg.write_text(text + "[planner]\nrrt=\nrrt.range=5\nest=\nrrtstar=\nrrtstar.name=RRT*prune\n"
                          "rrtstar.tree_pruning=1\nrrtstar=\n")
    sc = load_scenario(cfg)
    assert sc.planners == (("rrt", {"range": 5}), ("rrtstar", {"name": "RRT*prune", "tree_pruning": 1}),
                           ("rrtstar", {}))
    assert sc.unsupported_planners == ("est",) and sc.params_for("rrt") == {"range": 5}


@pytest.mark.parametrize("edit, needle", [
    (("[benchmark]", "[benchmark]\nwarp = 9"), "[benchmark].warp: unknown key"),
    (("name = maze_planar", "name = maze_planar\ncolour = red"), "[problem].colour: unknown key"),
    (("name = maze_planar", "name = maze_planar\ncontrol = kinematic_car"), "[problem].control: kinodynamic"),
    (("robot = car_robot.stl", "robot = missing.stl"), "missing.stl: cannot read the mesh file"),
    (("start.x = -7.0", "start.x = -9.9"), "start: the robot at"),
    (("goal.y = 7.0", "goal.y = 70.0"), "goal: position"),
    (("start.theta = 0.0", "start.theta = abc"), "[problem].start.theta: expected a finite number"),
])
def test_bad_cfg_exits_2_with_one_line(run_cli, tmp_path, problems, edit, needle):
    for mesh in ("maze_env.dae", "car_robot.stl"):
        (tmp_path / mesh).write_bytes((problems["SE2"].parent / mesh).read_bytes())
    cfg = tmp_path / "bad.cfg"
    cfg.write_text(problems["SE2"].read_text().replace(*edit))
    code, out, err = run_cli("plan", cfg, "--planner", "rrtconnect")
    assert code == 2 and out == "" and needle in err and str(cfg) in err and len(err.strip().splitlines()) == 1


# --- scenario files with space = SE2 / SE3 -----------------------------------------------------
def test_toml_rigid_scenarios_with_primitives(tmp_path):
    (tmp_path / "wall.stl").write_bytes(make_problems.box_mesh((4, -1, -1), (5, 1, 1)).export(file_type="stl"))
    toml = tmp_path / "s.toml"
    toml.write_text('space = "SE3"\nstart = [0, 0, 0, 0, 0, 0, 1]\ngoal = [8, 0, 0, 0, 0, 0, 1]\n'
                    'bounds = [[-2, -4, -4], [10, 4, 4]]\nrobot = { type = "capsule", radius = 0.2, length = 1.0 }\n'
                    'obstacles = [ { type = "mesh", file = "wall.stl" }, { type = "sphere", center = [2, 2, 0], '
                    'radius = 0.5 }, { type = "box", size = [1, 1, 1], center = [6, -2, 0], '
                    'quaternion = [0, 0, 0.3826834, 0.9238795] } ]\n')
    sc = load_scenario(toml)
    world = RigidWorld.from_scenario(sc)
    assert world.is_valid([0, 0, 0, 0, 0, 0, 1]) and not world.is_valid([4.1, 0, 0, 0, 0, 0, 1])
    assert world.clearance([2, 0.5, 0, 0, 0, 0, 1]) == pytest.approx(2 - 0.5 - 0.5 - 0.2, abs=1e-6)
    assert not world.motion_valid([0, 0, 0, 0, 0, 0, 1], [8, 0, 0, 0, 0, 0, 1])  # through the wall
    assert world.motion_valid([0, -3, 0, 0, 0, 0, 1], [8, -3, 0, 0, 0, 0, 1])
    planar = tmp_path / "p.toml"
    planar.write_text('space = "SE2"\nstart = [0, 0, 0]\ngoal = [6, 0, 0]\nrobot = { type = "polygon", '
                      'points = [[-1, -0.2], [1, -0.2], [1, 0.2], [-1, 0.2]] }\n'
                      'obstacles = [ { type = "disc", center = [3, 1.5], radius = 1.0 } ]\n')
    world = RigidWorld.from_scenario(load_scenario(planar))
    assert world.clearance([3, 0, 0]) == pytest.approx(1.5 - 1.0 - 0.2, abs=1e-4)  # FCL GJK: mesh to cylinder
    assert not world.is_valid([3, 0, math.pi / 2])  # turned, the bar reaches into the disc
    assert not world.motion_valid([3, 0, 0], [3, 0, math.pi / 2])


def test_motion_check_never_accepts_a_motion_clipping_a_thin_wall(tmp_path):
    (tmp_path / "thin.stl").write_bytes(make_problems.box_mesh((0, -1, -1), (0.001, 1, 1)).export(file_type="stl"))
    toml = tmp_path / "t.toml"
    toml.write_text('space = "R3"\nstart = [-5, 0, 0]\ngoal = [5, 0, 0]\nrobot = { type = "sphere", radius = 0.1 }\n'
                    'obstacles = [ { type = "mesh", file = "thin.stl" } ]\nbounds = [[-6, -6, -6], [6, 6, 6]]\n')
    world = RigidWorld.from_scenario(load_scenario(toml))
    assert world.is_valid([-5, 0, 0]) and world.is_valid([5, 0, 0])
    assert not world.motion_valid([-5, 0, 0], [5, 0, 0])
    assert world.motion_valid([-5, 0, 1.2], [5, 0, 1.2])


# --- planning and pictures ---------------------------------------------------------------------------
@pytest.mark.parametrize("space", ["SE2", "SE3"])
def test_plan_rrtconnect_on_generated_cfg(run_cli, tmp_path, problems, space):
    png = tmp_path / f"{space}.png"
    code, out, err = run_cli("plan", problems[space], "--planner", "rrtconnect", "--seed", "3", "--time", "20",
                             "--json", "--plot", png)
    assert code == 0, err
    record = json.loads(out)
    path = np.array(record["path"])
    assert record["valid"] is True and record["status"] == "Exact solution"
    assert path.shape[1] == (3 if space == "SE2" else 7) and record["min_clearance"] > 0
    assert densely_valid(problems[space], path)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_apf_planners_refuse_rigid_spaces(run_cli, problems):
    for planner in ("grid-apf", "apf"):
        code, out, err = run_cli("plan", problems["SE2"], "--planner", planner)
        assert code == 2 and "R^2 only" in err and "SE2" in err.upper() and len(err.strip().splitlines()) == 1


def test_default_planner_of_a_cfg_is_its_first(problems):
    from kns_ompl.planning import default_planner

    assert default_planner(load_scenario(problems["SE2"])) == "rrtconnect"
    assert default_planner(load_scenario("SE01")) == "grid-apf"
    with pytest.raises(ConfigError):
        from kns_ompl.ompl_adapter import make_problem
        from kns_ompl.planners import make_planner

        make_planner("grid-apf", make_problem(load_scenario(problems["SE3"])).si)


def test_continuous_apf_steers_a_sphere_in_r3(run_cli, tmp_path):
    toml = tmp_path / "r3.toml"
    toml.write_text('space = "R3"\nstart = [0, 0, 0]\ngoal = [14, 0.5, 0.3]\nbounds = [[-5, -5, -5], [20, 5, 5]]\n'
                    'robot = { type = "sphere", radius = 0.3 }\nobstacles = [ { type = "sphere", center = [5, 1.2, 0],'
                    ' radius = 1.0 }, { type = "box", size = [1, 1, 1], center = [7.5, -2, 0] } ]\n')
    code, out, err = run_cli("plan", toml, "--planner", "apf", "--param", "eta=1", "--json")
    record = json.loads(out)
    assert code == 0 and record["valid"] is True and record["path"][-1] == [14.0, 0.5, 0.3]
    assert 14.0 < record["length"] < 15.0 and record["min_clearance"] > 0.5
    # the repulsion is felt: the path bends away from the sphere at y = 1.2
    assert min(y for x, y, z in record["path"] if 4 < x < 6) < 0.2
    code, _, err = run_cli("plan", toml, "--planner", "grid-apf")
    assert code == 2 and "R^2 only" in err


ALL_POSTS = "kns,kns-safe,rdp,ompl-reduce,ompl-shortcut,ompl-rope,ompl-max,ompl-bspline"
VALID_BY_DESIGN = {"none", "kns-safe", "ompl-reduce", "ompl-shortcut", "ompl-rope", "ompl-max", "ompl-bspline"}


@pytest.mark.slow
@pytest.mark.parametrize("space", ["SE2", "SE3"])
def test_simplify_with_every_postprocessor(run_cli, tmp_path, problems, space):
    png = tmp_path / "s.png"
    code, out, err = run_cli("simplify", problems[space], "--planner", "rrtconnect", "--seed", "1", "--time", "20",
                             "--post", ALL_POSTS, "--json", "--plot", png)
    assert code == 0, err
    rows = {row["post"]: row for row in json.loads(out)}
    assert set(rows) == {"none", *ALL_POSTS.split(",")}
    for post, row in rows.items():
        path = np.array(row["path"])
        assert path.shape[1] == (3 if space == "SE2" else 7)
        assert np.allclose(path[0], rows["none"]["path"][0]) and np.allclose(path[-1], rows["none"]["path"][-1])
        dense = densely_valid(problems[space], path)
        assert row["valid"] == dense or (dense and not row["valid"])  # the checker never accepts a collision
        if post in VALID_BY_DESIGN:
            assert row["valid"] and dense, post
    assert rows["kns-safe"]["length"] <= rows["none"]["length"] + 1e-9
    assert rows["kns-safe"]["waypoints"] <= rows["none"]["waypoints"]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _bench_rows(db: Path) -> list[dict]:
    """The raw planners' runs; asserts that every post-processed entry P+K holds as many."""
    import sqlite3

    with sqlite3.connect(db) as con:
        con.row_factory = sqlite3.Row
        rows = [dict(r) for r in con.execute("SELECT runs.*, plannerConfigs.name AS entry FROM runs JOIN "
                                             "plannerConfigs ON plannerConfigs.id = runs.plannerid")]
    raw = [r for r in rows if "+" not in r["entry"]]
    counts = {}
    for r in rows:
        counts[r["entry"]] = counts.get(r["entry"], 0) + 1
    assert len(counts) > 1 and set(counts.values()) == {len(raw)}, counts
    return raw


@pytest.mark.slow
def test_bench_a_cfg_5_runs_every_postprocessor(run_cli, tmp_path, problems):
    cfg = tmp_path / "window.cfg"
    for mesh in ("window_env.dae", "bar_robot.stl"):
        (tmp_path / mesh).write_bytes((problems["SE3"].parent / mesh).read_bytes())
    text = problems["SE3"].read_text().replace("time_limit = 10.0", "time_limit = 5.0")
    cfg.write_text(text.split("[planner]")[0] + "[planner]\nrrtconnect=\nest=\n")
    code, out, err = run_cli("bench", cfg, "--out", tmp_path / "out")
    assert code == 0, err
    assert "skipped" in err and "est" in err
    rows = _bench_rows(tmp_path / "out" / "benchmark.db")
    assert len(rows) == 5 and all(r["solved"] == 1 and r["correct_solution"] == 1 for r in rows)
    for post in VALID_BY_DESIGN - {"none"}:
        column = post.replace("-", "_")
        assert all(r[f"{column}_valid"] == 1 for r in rows), post
        assert all(r[f"{column}_length"] <= r["none_length"] + 1e-6 for r in rows if post != "ompl-bspline"), post
    assert (tmp_path / "out" / "window_3d-1.log").read_text().count("geometric_RRTConnect") >= 1


@pytest.mark.slow
def test_cfg_as_a_scenario_of_a_bench_config(run_cli, tmp_path, problems):
    config = tmp_path / "b.toml"
    config.write_text(f'runs = 5\ntime_limit = 5.0\nscenarios = ["{problems["SE2"]}"]\nplanners = ["rrtconnect"]\n'
                      'postprocessors = ["kns-safe", "rdp", "ompl-shortcut"]\n')
    code, out, err = run_cli("bench", config, "--out", tmp_path / "out")
    assert code == 0, err
    rows = _bench_rows(tmp_path / "out" / "benchmark.db")
    assert len(rows) == 5 and all(r["correct_solution"] == 1 and r["kns_safe_valid"] == 1 for r in rows)
    assert all(r["ompl_shortcut_valid"] == 1 and r["kns_safe_length"] <= r["none_length"] for r in rows)


@pytest.mark.parametrize("robot, extra, needle", [
    ('{ type = "sphere", radius = 0.2, colour = 1 }', "", "robot.colour"),
    ('{ type = "polygon", points = [[0, 0], [1, 1], [1, 0], [0, 1]] }', "", "robot.points: the polygon must be convex"),
    ('{ type = "sphere", radius = 0.2 }', 'obstacles = [ { type = "mesh", file = "none.stl" } ]', "obstacles[0].file: mesh"),
    ('{ type = "sphere", radius = -1 }', "", "robot.radius: must be > 0"),
    ('{ type = "sphere", radius = 0.2 }', 'obstacles = [ { type = "disc", center = [0, 0], radius = 1 } ]',
     "start: the robot at (0, 0, 0) collides"),
])
def test_bad_rigid_toml_exits_2_with_one_line(run_cli, tmp_path, robot, extra, needle):
    toml = tmp_path / "bad.toml"
    toml.write_text(f'space = "SE2"\nstart = [0, 0, 0]\ngoal = [5, 5, 0]\nbounds = [[-9, -9], [9, 9]]\nrobot = {robot}\n'
                    f"{extra}\n")
    code, out, err = run_cli("plan", toml, "--planner", "rrtconnect")
    assert code == 2 and out == "" and needle in err and str(toml) in err and len(err.strip().splitlines()) == 1


OMPLAPP_PATHS = [("2D/Maze_planar.cfg", "2D/Maze_planar.path"), ("2D/BugTrap_planar.cfg", "2D/BugTrap_planar.path"),
                 ("3D/cubicles.cfg", "3D/cubicles.path"), ("3D/Twistycool.cfg", "3D/Twistycool.path"),
                 ("3D/Easy.cfg", "3D/Easy.path")]  # the fully valid ones: scenarios/README.md lists the rest


@pytest.mark.parametrize("cfg, solution", OMPLAPP_PATHS)
def test_omplapp_solution_paths_are_valid_in_our_world(cfg, solution):
    """With OMPL.app's resources/ folder in $OMPLAPP_RESOURCES: its published paths are valid for our checker."""
    import os

    root = os.environ.get("OMPLAPP_RESOURCES")
    if not root or not (Path(root) / cfg).is_file():
        pytest.skip("set OMPLAPP_RESOURCES to an OMPL.app checkout's resources/ folder")
    world = RigidWorld.from_scenario(load_scenario(Path(root) / cfg))
    path = np.loadtxt(Path(root) / solution)
    assert world.states_valid(path).all()
    assert world.motions_valid(path[:-1], path[1:]).all()


def test_kns_safe_margin_is_refused_for_rigid_bodies(run_cli, problems):
    code, out, err = run_cli("simplify", problems["SE3"], "--planner", "rrtconnect", "--seed", "1",
                             "--post", "kns-safe:margin=0.3")
    assert code == 2 and "rigid body in SE3: use margin=0" in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("space, q0, q1", [
    ("SE2", [0, 0, 3.0], [1, 2, -3.0]), ("SE2", [0, 0, -1.0], [1, -2, 2.5]),
    ("SE3", [0, 0, 0, 0, 0, 0, 1], [1, 2, 3, 0.5, 0.5, 0.5, 0.5]),
    ("SE3", [0, 0, 0, 0.2, 0.1, 0.0, 0.97467943], [1, 0, 0, -0.5, -0.5, -0.5, -0.5]),
])
def test_the_checked_motion_is_the_one_ompl_interpolates(space, q0, q1):
    from kns_ompl._rigid_adapter import make_rigid_space, rigid_array_to_state, rigid_state_to_array

    bounds = [[-5] * (2 if space == "SE2" else 3), [5] * (2 if space == "SE2" else 3)]
    ompl_space = make_rigid_space(space, bounds)
    a, b = rigid_array_to_state(space, ompl_space, q0), rigid_array_to_state(space, ompl_space, q1)
    out = ompl_space.allocState()
    for t in (0.0, 0.25, 0.5, 0.9, 1.0):
        ompl_space.interpolate(a, b, t, out)
        ours = interpolate(space, q0, q1, t)[0]
        theirs = rigid_state_to_array(space, out)
        if space == "SE3" and ours[3:] @ theirs[3:] < 0:
            theirs[3:] *= -1  # q and -q are one rotation
        if space == "SE2":  # pi and -pi are one angle
            ours[2] = theirs[2] + math.remainder(ours[2] - theirs[2], 2 * math.pi)
        assert np.allclose(ours, theirs, atol=1e-9), (t, ours, theirs)


def test_sampled_motion_check_is_available_for_comparison(problems):
    from kns_ompl.ompl_adapter import make_problem

    exact = make_problem(load_scenario(problems["SE2"]))
    sampled = make_problem(load_scenario(problems["SE2"]), motion="sampled")
    assert exact.motion_validator is not None and sampled.motion_validator is None
    with pytest.raises(ConfigError, match="motion check"):
        make_problem(load_scenario(problems["SE2"]), motion="swept")
