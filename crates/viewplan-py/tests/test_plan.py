"""viewplan.plan against `viewplan plan`: the same plan from the same inputs, errors with the
same messages."""

import json

import numpy as np
import pytest

import viewplan


def read_plan(folder):
    with open(folder / "plan.json") as f:
        return json.load(f)


def assert_same_poses(plan, document):
    poses = document["poses"]
    assert len(plan) == len(poses) > 0
    assert plan.joint_names == document["inputs"]["cell"]["joints"]
    q = np.array([p["q"] for p in poses])
    np.testing.assert_allclose(plan.joint_values, q, rtol=0, atol=1e-12)
    for name in ("camera_in_object", "object_in_world", "camera_in_world"):
        expected = np.array([p[name] for p in poses])
        np.testing.assert_allclose(getattr(plan, name), expected, rtol=0, atol=1e-12)


def test_the_builtin_gear_plans_as_the_cli_plans_it(cli, tmp_path):
    cli("plan", "--example", "gear", "--out", tmp_path / "cli")
    document = read_plan(tmp_path / "cli")
    plan = viewplan.plan(viewplan.example("gear"))
    assert plan.method == "global"
    assert_same_poses(plan, document)
    totals = document["totals"]
    assert plan.coverage_by_count == pytest.approx(totals["coverage"]["count"], abs=1e-15)
    assert plan.coverage_by_area == pytest.approx(totals["coverage"]["area"], abs=1e-15)
    assert plan.lp_bound == pytest.approx(totals["ilp"]["lp_bound"], abs=1e-9)
    # The faces it leaves unseen are plan.json's, and each face's hits add up to the poses'.
    unseen = np.flatnonzero(plan.inspectable & (plan.face_hits == 0))
    assert unseen.tolist() == totals["faces_uncovered"]
    assert plan.face_hits.sum() == sum(p["faces_covered"] for p in document["poses"])


def test_keyword_options_are_the_cli_flags(cli, tmp_path):
    cli(
        "plan", "--example", "hirth", "--method", "bo", "--seed", "3", "--ipcs", "12",
        "--bo-iterations", "8", "--cover-time-limit", "20", "--no-reachable",
        "--out", tmp_path / "cli",
    )
    plan = viewplan.plan(
        viewplan.example("hirth"), method="bo", seed=3, ipcs=12, bo_iterations=8,
        cover_time_limit=20, reachable=False,
    )
    document = read_plan(tmp_path / "cli")
    assert_same_poses(plan, document)
    assert document["inputs"]["bo_iterations"] == 8
    assert document["inputs"]["bo_refit_every"] == 5
    # The refit interval reaches the optimiser the same way from both.
    cli(
        "plan", "--example", "hirth", "--method", "bo", "--seed", "3", "--ipcs", "12",
        "--bo-iterations", "30", "--bo-refit-every", "1", "--cover-time-limit", "20",
        "--no-reachable", "--out", tmp_path / "cli1",
    )
    every_step = viewplan.plan(
        viewplan.example("hirth"), method="bo", seed=3, ipcs=12, bo_iterations=30,
        bo_refit_every=1, cover_time_limit=20, reachable=False,
    )
    document = read_plan(tmp_path / "cli1")
    assert_same_poses(every_step, document)
    assert document["inputs"]["bo_refit_every"] == 1
    # A different seed is a different plan: the seed reaches the planner.
    other = viewplan.plan(
        viewplan.example("hirth"), method="bo", seed=4, ipcs=12, bo_iterations=8, reachable=False
    )
    assert other.joint_values.shape != plan.joint_values.shape or not np.array_equal(
        other.joint_values, plan.joint_values
    )


def test_write_leaves_the_cli_files_and_the_same_plan(tmp_path):
    plan = viewplan.plan(viewplan.example("parallelepiped"), method="bc", reachable=False)
    plan.write(tmp_path / "out")
    for name in ("plan.json", "coverage.ply", "coverage.glb", "report.html"):
        assert (tmp_path / "out" / name).stat().st_size > 0
    assert_same_poses(plan, read_plan(tmp_path / "out"))
    assert json.loads(plan.to_json())["poses"] == read_plan(tmp_path / "out")["poses"]


def test_write_into_a_file_path_raises_oserror(tmp_path):
    plan = viewplan.plan(viewplan.example("parallelepiped"), method="bc", reachable=False)
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    with pytest.raises(OSError):
        plan.write(blocker / "out")


def test_a_mesh_file_and_its_arrays_give_one_plan(cli, tmp_path):
    # `viewplan example` writes binary PLY with float32 coordinates: the file holds exactly
    # the arrays `example` returns, rounded to float32 (as a trimesh user would load them).
    cli("example", "hirth", "--out", tmp_path / "hirth.ply")
    from_file = viewplan.plan(tmp_path / "hirth.ply", method="bc", reachable=False)
    v, f = viewplan.example("hirth")
    v32 = v.astype(np.float32)
    from_arrays = viewplan.plan((v32, f.astype(np.int32)), method="bc", reachable=False)
    assert len(from_file) > 0
    assert np.array_equal(from_file.joint_values, from_arrays.joint_values)
    assert np.array_equal(from_file.face_hits, from_arrays.face_hits)


def test_a_truncated_mesh_raises_the_cli_message(cli, tmp_path):
    bad = tmp_path / "broken.stl"
    cli("example", "gear", "--out", bad)
    data = bad.read_bytes()
    bad.write_bytes(data[: len(data) // 2])
    run = cli("plan", bad, "--out", tmp_path / "never", check=False)
    assert run.returncode != 0
    cli_message = run.stderr.strip().splitlines()[-1]
    assert cli_message.startswith("error: ")
    with pytest.raises(ValueError) as e:
        viewplan.plan(bad)
    assert str(e.value) == cli_message[len("error: "):]
    assert "truncated" in str(e.value)
    assert not (tmp_path / "never").exists()


def test_an_unreadable_cell_raises_the_cli_message(cli, tmp_path):
    cell = tmp_path / "cell.toml"
    cell.write_text("[robot]\nurdf = 3\nbogus_key = 1\n")
    run = cli("plan", "--example", "gear", "--cell", cell, "--out", tmp_path / "never", check=False)
    assert run.returncode != 0
    with pytest.raises(ValueError) as e:
        viewplan.plan(viewplan.example("gear"), cell=cell)
    assert "unknown field `robot`" in str(e.value)
    assert run.stderr.strip() == "error: " + str(e.value).strip()


def test_bad_arrays_are_named():
    v, f = viewplan.example("parallelepiped")
    v = v.copy()
    v[0, 1] = np.nan
    with pytest.raises(ValueError, match=r"^\(vertices, faces\) arrays: vertex 0 has a NaN"):
        viewplan.plan((v, f))
    with pytest.raises(ValueError, match="refers to vertex"):
        viewplan.plan((viewplan.example("parallelepiped")[0], f + 1000))
    with pytest.raises(ValueError, match=r"vertices must be an \(n, 3\) array"):
        viewplan.plan((np.zeros((4, 2)), f))
    with pytest.raises(ValueError, match="integers"):
        viewplan.plan((v, f.astype(float)))
    with pytest.raises(ValueError, match="empty|no face"):
        viewplan.plan((np.zeros((0, 3)), np.zeros((0, 3), dtype=int)))
    with pytest.raises(ValueError, match="file path"):
        viewplan.plan(42)


def test_bad_options_are_named_by_their_keyword():
    part = viewplan.example("parallelepiped")
    with pytest.raises(ValueError, match=r"^ipcs \(number of candidates \(IPCs\)\): must be at least 1"):
        viewplan.plan(part, ipcs=0)
    with pytest.raises(ValueError, match="unknown option `ipc`"):
        viewplan.plan(part, ipc=10)
    with pytest.raises(ValueError, match="option `ipcs` must be a whole number"):
        viewplan.plan(part, ipcs="ten")
    with pytest.raises(ValueError, match="option `ipcs` must be a whole number"):
        viewplan.plan(part, ipcs=True)
    with pytest.raises(ValueError, match="unknown method `greedy`"):
        viewplan.plan(part, method="greedy")
    with pytest.raises(ValueError, match="unknown unit `cm`"):
        viewplan.plan(part, units="cm")
    with pytest.raises(ValueError, match="coverage_target"):
        viewplan.plan(part, coverage_target=1.5)
    with pytest.raises(ValueError, match=r"^bo_refit_every \(GP refit interval\): must be at least 1"):
        viewplan.plan(part, method="bo", bo_refit_every=0)
    with pytest.raises(ValueError, match="unknown example part `cog`"):
        viewplan.example("cog")
    assert set(viewplan.OPTIONS) >= {"ipcs", "cover_time_limit", "reachable"}


def test_the_same_seed_gives_the_same_plan():
    part = viewplan.example("hirth")
    a = viewplan.plan(part, method="ws", seed=7, reachable=False)
    b = viewplan.plan(part, method="ws", seed=7, reachable=False)
    assert np.array_equal(a.joint_values, b.joint_values)
    assert np.array_equal(a.face_hits, b.face_hits)


def test_a_sensor_is_a_preset_name_or_a_file(cli, tmp_path):
    part = viewplan.example("parallelepiped")
    default = viewplan.plan(part, method="bc", reachable=False)
    named = viewplan.plan(part, method="bc", reachable=False, sensor="zivid-one-plus-s")
    (tmp_path / "zivid.toml").write_text(cli("sensor", "show", "zivid-one-plus-s", "--toml").stdout)
    from_file = viewplan.plan(part, method="bc", reachable=False, sensor=tmp_path / "zivid.toml")
    assert np.array_equal(default.joint_values, named.joint_values)
    assert np.array_equal(default.joint_values, from_file.joint_values)
    with pytest.raises(ValueError, match="no built-in sensor of that name"):
        viewplan.plan(part, sensor="zivid-2-plus")
