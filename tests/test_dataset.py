"""Grasp datasets: Parquet tables, atomic per-object writes, resume after kill -9, failures, Dask."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import polydactyl as pd
from polydactyl.cli import main
from polydactyl.dataset import DatasetOptions, build_dataset, expand_inputs, label_object, read_dataset
from polydactyl.errors import InvalidInputError

pytest.importorskip("pyarrow", reason="the scale extra (pip install -e '.[scale]') runs these")

FAST = DatasetOptions(tasks=("grips", "antipodal"), top=3)  # deterministic tasks (no time budget)


def _objects(tmp_path, n=6):
    import trimesh

    folder = tmp_path / "objects"
    folder.mkdir()
    rng = np.random.default_rng(0)
    for i in range(n):
        m = trimesh.creation.box(extents=rng.uniform(0.03, 0.1, size=3))
        m.export(folder / f"box{i}.stl")
    (folder / "bad.stl").write_bytes(b"solid x\nendsolid x\n")  # no faces: a failure, not a crash
    return folder


def _table(out):
    objects, grasps = read_dataset(out)
    drop = ["seconds", "timings"]
    o = objects.drop(columns=[c for c in drop if c in objects])
    o = o.sort_values("object_key").reset_index(drop=True)
    g = grasps.drop(columns=[c for c in drop if c in grasps])
    g = g.sort_values(["object_key", "task", "label", "rank"]).reset_index(drop=True)
    return o, g


def test_a_dataset_of_objects(tmp_path):
    folder = _objects(tmp_path)
    out = tmp_path / "ds"
    s = build_dataset([folder], out, FAST, workers=1)
    assert s.objects == 7 and s.done == 6 and s.failed == 1 and s.grasps > 0
    assert "bad.stl" in s.failures[0]["path"] and "faces" in s.failures[0]["error"]
    assert len(list((out / "failures").glob("*.json"))) == 1
    objects, grasps = read_dataset(out)
    assert len(objects) == 6 and set(grasps["task"]) == {"grip:equilibrium", "grip:closure", "antipodal"}
    # every stored grasp is what the foundation says of its contacts
    for _, r in grasps.sample(10, random_state=0).iterrows():
        P, N = np.array(r["points"].tolist()), np.array(r["normals"].tolist())
        if r["model"] == "frictionless":
            c = pd.force_closure(P, N, torque_reference=r["torque_reference"], torque_scale=r["torque_scale"])
        else:
            c = pd.force_closure(P, N, r["mu"], model="soft", torsion=r["torsion"], cone="pyramid:8")
        assert bool(c.closure) == bool(r["force_closure"])
        assert r["min_edge_distance"] >= r["clearance"] * (1 - 1e-6)
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["done"] == 6 and manifest["options"]["tasks"] == ["grips", "antipodal"]
    # the folder holds a dataset: refused without resume, nothing redone with it
    with pytest.raises(InvalidInputError, match="resume"):
        build_dataset([folder], out, FAST, workers=1)
    again = build_dataset([folder], out, FAST, workers=1, resume=True)
    assert again.skipped == 6 and again.done == 0 and again.failed == 1
    # other options are another dataset: nothing skipped
    other = build_dataset([folder], out, DatasetOptions(tasks=("grips",)), workers=1, resume=True)
    assert other.skipped == 0 and other.done == 6


def test_kill_minus_nine_then_resume_gives_the_same_dataset(tmp_path):
    folder = _objects(tmp_path, n=10)
    ref = tmp_path / "ref"
    build_dataset([folder], ref, FAST, workers=1)
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "polydactyl", "dataset", str(folder), "--out", str(out), "--tasks",
           "grips,antipodal", "--top", "3", "--workers", "1"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 120
    while time.time() < deadline:
        done = list((out / "objects").glob("*.parquet")) if (out / "objects").is_dir() else []
        if len(done) >= 3:
            break
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    finished = len(list((out / "objects").glob("*.parquet")))
    assert 3 <= finished < 10, "the run should have been killed mid-way"
    assert main(["dataset", str(folder), "--out", str(out), "--tasks", "grips,antipodal", "--top", "3",
                 "--workers", "1", "--resume"]) == 0
    assert not list(out.rglob(".*.tmp")), "a killed run's partial files are cleaned up"
    o1, g1 = _table(ref)
    o2, g2 = _table(out)
    assert o1.drop(columns=["path"]).equals(o2.drop(columns=["path"]))
    assert len(g1) == len(g2)
    for col in ("task", "rank", "force_closure", "fingers"):
        assert (g1[col] == g2[col]).all()
    assert np.allclose(np.vstack(g1["margin"].fillna(0)), np.vstack(g2["margin"].fillna(0)))


@pytest.mark.slow
def test_a_local_dask_cluster_gives_the_same_dataset(tmp_path):
    distributed = pytest.importorskip("distributed")
    folder = _objects(tmp_path, n=4)
    local = tmp_path / "local"
    build_dataset([folder], local, FAST, workers=2)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        s = build_dataset([folder], tmp_path / "dask", FAST, scheduler=client)
    assert s.done == 4 and s.failed == 1
    o1, g1 = _table(local)
    o2, g2 = _table(tmp_path / "dask")
    assert o1.equals(o2) and len(g1) == len(g2) and (g1["force_closure"] == g2["force_closure"]).all()


def test_time_limit_and_bad_options(tmp_path):
    folder = _objects(tmp_path, n=1)
    # each planning task gets at most what is left of the object's time; the next one then does not start
    # (a million evaluations: far more than 0.5 s on any machine, however fast the planner gets)
    opts = DatasetOptions(tasks=("plan:3", "plan:4"), budget=5.0, time_limit=0.5, evaluations=1_000_000)
    t = time.perf_counter()
    r = label_object(folder / "box0.stl", opts)
    assert time.perf_counter() - t < 3.0
    assert r["error"] is not None and "time limit of 0.5 s exceeded" in r["error"]
    assert "plan:4" not in r["error"].split("finished:")[1]  # the second task never ran
    with pytest.raises(InvalidInputError, match="unknown tasks"):
        DatasetOptions(tasks=("shake",))
    with pytest.raises(InvalidInputError, match="2 to 5"):
        DatasetOptions(tasks=("plan:9",))
    with pytest.raises(InvalidInputError, match="matches no object"):
        expand_inputs([str(tmp_path / "nothing-*.obj")])
    assert main(["dataset", str(tmp_path / "none"), "--out", str(tmp_path / "x")]) == 2


def test_cli_summary_and_globs(tmp_path, capsys):
    folder = _objects(tmp_path, n=2)
    assert main(["dataset", str(folder / "box*.stl"), "box:0.1,0.06,0.04", "--out", str(tmp_path / "ds"),
                 "--tasks", "grips", "--workers", "1", "--json"]) == 2  # a spec string is not a file
    capsys.readouterr()
    assert main(["dataset", str(folder / "box*.stl"), "--out", str(tmp_path / "ds"), "--tasks", "grips",
                 "--workers", "1", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["objects"] == 2 and doc["done"] == 2


def test_the_documented_queries_run(tmp_path):
    duckdb = pytest.importorskip("duckdb")
    folder = _objects(tmp_path, n=3)
    out = tmp_path / "grasps-ds"
    build_dataset([folder], out, DatasetOptions(tasks=("plan:3",), budget=0.3, top=4), workers=1)
    text = open(os.path.join(os.path.dirname(__file__), "..", "docs", "datasets.md")).read()
    sql = text.split("```sql")[1].split("```")[0].replace("grasps-ds", str(out))
    rows = duckdb.sql(sql).df()
    objects, grasps = read_dataset(out)
    expect = grasps[(grasps.task == "plan:3") & (grasps.epsilon > 0.05)]
    assert len(rows) == len(expect.sort_values("epsilon").groupby("object_key").head(10))
    assert (rows.epsilon > 0.05).all()


def test_the_poses_task_writes_gripper_poses(tmp_path):
    pytest.importorskip("fcl")
    folder = _objects(tmp_path, n=2)
    out = tmp_path / "ds"
    s = build_dataset([folder], out, DatasetOptions(tasks=("poses",), top=4, gripper="franka"), workers=1)
    assert s.done == 2
    _, grasps = read_dataset(out)
    poses = grasps[grasps.task == "poses"]
    assert len(poses) > 0 and set(poses.gripper) == {"franka"}
    for _, r in poses.iterrows():
        T = np.array([list(row) for row in r.pose])
        P = np.array([list(p) for p in r.points])
        assert T.shape == (4, 4) and np.allclose(T[:3, 3], P.mean(axis=0))
        assert r.width <= 0.08 and 0 <= r.robustness <= 1 and r.force_closure


PLANNED = DatasetOptions(tasks=("grips", "minimal", "plan:3", "antipodal"), top=3, evaluations=300)


def _same_rows(a, b):
    """Every column of every row equal (timings aside): the dataset is deterministic."""
    o1, g1 = _table(a)
    o2, g2 = _table(b)
    assert o1.drop(columns=["path"]).equals(o2.drop(columns=["path"]))
    assert list(g1.columns) == list(g2.columns) and len(g1) == len(g2)
    for col in g1.columns:
        x, y = g1[col].tolist(), g2[col].tolist()
        assert json.dumps(x, default=str) == json.dumps(y, default=str), col


def test_planned_datasets_are_the_same_with_one_or_two_workers_and_after_a_kill(tmp_path):
    """Planning is budgeted in evaluations: the rows are the same bit for bit however the run was split."""
    folder = _objects(tmp_path, n=6)
    one = tmp_path / "one"
    s = build_dataset([folder], one, PLANNED, workers=1)
    assert s.done == 6 and s.grasps > 6 * 3
    two = tmp_path / "two"
    build_dataset([folder], two, PLANNED, workers=2)
    _same_rows(one, two)
    out = tmp_path / "killed"
    args = ["dataset", str(folder), "--out", str(out), "--tasks", "grips,minimal,plan:3,antipodal",
            "--top", "3", "--evaluations", "300", "--workers", "1"]
    proc = subprocess.Popen([sys.executable, "-m", "polydactyl", *args], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 180
    while time.time() < deadline:
        if (out / "objects").is_dir() and len(list((out / "objects").glob("*.parquet"))) >= 2:
            break
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert 2 <= len(list((out / "objects").glob("*.parquet"))) < 6, "the run should have been killed mid-way"
    assert main([*args, "--resume"]) == 0
    _same_rows(one, out)


def test_the_summary_counts_failed_tasks(tmp_path, capsys):
    """Fingers of 30% of the largest radius fit no closure grip on a flat box (its contacts, kept that far
    from the edges, all meet at face centres): the object is labelled, its closure task fails, and the summary
    says so (it used to say '0 failed')."""
    import trimesh

    folder = tmp_path / "objs"
    folder.mkdir()
    trimesh.creation.box(extents=(0.05, 0.03, 0.02)).export(folder / "flat.stl")
    trimesh.creation.box(extents=(0.05, 0.05, 0.05)).export(folder / "cube.stl")
    out = tmp_path / "ds"
    opts = DatasetOptions(tasks=("grips",), finger_fraction=0.3)
    s = build_dataset([folder], out, opts, workers=1)
    assert s.failed == 0 and s.done == 2
    objects, _ = read_dataset(out)
    errs = {os.path.basename(p): json.loads(e) for p, e in zip(objects["path"], objects["task_errors"],
                                                                 strict=True)}
    assert s.failed_tasks == sum(len(e) for e in errs.values()) >= 1
    assert s.task_failures == {"grips": s.failed_tasks}
    assert "InfeasibleError" in errs["flat.stl"]["grips"]


# ------------------------------------------------------------------------- round-3 hardening (#30)


def test_a_single_path_is_one_input(tmp_path, monkeypatch):
    """A str or PathLike is one input, never iterated character by character (which took "/" as a folder
    and walked the whole file system)."""
    folder = _objects(tmp_path, n=1)
    one = folder / "box0.stl"
    for inputs in (str(one), one):
        out = tmp_path / f"ds-{type(inputs).__name__}"
        s = build_dataset(inputs, out, FAST, workers=1)
        assert s.objects == 1 and s.done == 1
    with pytest.raises(InvalidInputError, match="iterable of paths"):
        build_dataset(3, tmp_path / "x", FAST, workers=1)
    with pytest.raises(InvalidInputError, match="paths"):
        build_dataset([str(one), 3], tmp_path / "x", FAST, workers=1)
    with pytest.raises(InvalidInputError, match="empty"):
        build_dataset([], tmp_path / "x", FAST, workers=1)
    assert not (tmp_path / "x").exists()


def test_bad_destinations_are_refused_and_nothing_is_created(tmp_path):
    folder = _objects(tmp_path, n=1)
    afile = tmp_path / "afile"
    afile.write_text("x")
    with pytest.raises(InvalidInputError, match="is a file"):
        build_dataset([folder], afile, FAST, workers=1)
    with pytest.raises(InvalidInputError, match="cannot create"):
        build_dataset([folder], afile / "sub", FAST, workers=1)
    with pytest.raises(InvalidInputError, match="cannot create"):
        build_dataset([folder], "/proc/polydactyl-nope/ds", FAST, workers=1)


def test_scheduler_errors_are_quick_and_leave_no_folder(tmp_path):
    pytest.importorskip("distributed")
    folder = _objects(tmp_path, n=1)
    out = tmp_path / "ds"
    with pytest.raises(InvalidInputError, match="scheduler address"):
        build_dataset([folder], out, FAST, scheduler="notaurl")
    t0 = time.perf_counter()
    with pytest.raises(InvalidInputError, match="no Dask scheduler answered"):
        build_dataset([folder], out, FAST, scheduler="tcp://127.0.0.1:9")  # a closed port
    assert time.perf_counter() - t0 < 15.0
    assert not out.exists()
    rc = main(["dataset", str(folder), "--out", str(out), "--scheduler", "notaurl"])
    assert rc == 2 and not out.exists()


@pytest.mark.parametrize("kw,match", [
    ({"gripper": "foo"}, "neither a built-in"),
    ({"gripper": "hand3", "tasks": ("poses",)}, "is a hand"),
    ({"gripper": "robotiq_2f85"}, "only by the poses task"),
])
def test_a_gripper_that_cannot_apply_is_refused(kw, match):
    with pytest.raises(InvalidInputError, match=match):
        DatasetOptions(**kw)


def test_an_empty_dataset_reads_as_frames_with_the_schema(tmp_path):
    folder = tmp_path / "objs"
    folder.mkdir()
    (folder / "bad.stl").write_bytes(b"solid x\nendsolid x\n")
    out = tmp_path / "ds"
    s = build_dataset([folder], out, FAST, workers=1)
    assert s.done == 0 and s.failed == 1
    objects, grasps = read_dataset(out)
    assert len(objects) == 0 and len(grasps) == 0
    from polydactyl.dataset import GRASP_COLUMNS, OBJECT_COLUMNS

    assert list(objects.columns) == list(OBJECT_COLUMNS) and list(grasps.columns) == list(GRASP_COLUMNS)
    with pytest.raises(InvalidInputError, match="not a dataset"):
        read_dataset(tmp_path / "nothing-here")


def test_the_schema_constants_are_the_written_columns(tmp_path):
    """OBJECT_COLUMNS and GRASP_COLUMNS (what an empty dataset reads as) are exactly what is written."""
    from polydactyl.dataset import GRASP_COLUMNS, OBJECT_COLUMNS

    out = tmp_path / "ds"
    build_dataset([_objects(tmp_path, n=1) / "box0.stl"], out, FAST, workers=1)
    objects, grasps = read_dataset(out)
    assert set(objects.columns) == set(OBJECT_COLUMNS)
    assert set(grasps.columns) == set(GRASP_COLUMNS)


def test_the_summary_says_where_the_time_went(tmp_path):
    """Per-task worker seconds in the summary and the manifest (what objects/s/core is made of): every task
    run appears, and the totals are the objects' own timings summed."""
    out = tmp_path / "ds"
    s = build_dataset([_objects(tmp_path, n=2)], out, FAST, workers=1)
    assert {"load", "grips", "antipodal"} <= set(s.task_seconds)
    assert all(v > 0 for v in s.task_seconds.values())
    assert sum(s.task_seconds.values()) <= s.seconds * 1.01 + 0.05  # one worker: within the wall time
    objects, _ = read_dataset(out)
    per = [json.loads(t) for t in objects["timings"]]
    assert s.task_seconds["grips"] == pytest.approx(sum(p["grips"] for p in per), rel=1e-6, abs=1e-5)
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["task_seconds"] == pytest.approx(s.task_seconds, rel=1e-6)


def test_a_stored_grasp_is_drawn_on_its_object_as_labelled(tmp_path):
    """dataset_grasp / view DATASET --object --task --rank: the row's contacts lie on the reloaded object."""
    from polydactyl.dataset import dataset_grasp
    from polydactyl.io import grasp_documents, parse_grasp
    from polydactyl.objects.surface_check import require_on_object

    folder = _objects(tmp_path, n=2)
    out = tmp_path / "ds"
    build_dataset([folder], out, DatasetOptions(tasks=("grips", "antipodal"), top=3, units="mm"), workers=1)
    objects, grasps = read_dataset(out)
    with pytest.raises(InvalidInputError, match="holds 2 objects; pick one with --object"):
        dataset_grasp(out)
    o, doc, row = dataset_grasp(out, "box1.stl", "grip:closure")
    assert o.units == "m" and o.scale == pytest.approx(1e-3)  # loaded as labelled: millimetres
    want = grasps[(grasps["object_key"] == row["object_key"]) & (grasps["task"] == "grip:closure")]
    np.testing.assert_allclose(parse_grasp(grasp_documents(doc)[0]).points,
                               np.array(want.iloc[0]["points"].tolist()))
    P, N = np.array(want.iloc[0]["points"].tolist()), np.array(want.iloc[0]["normals"].tolist())
    require_on_object(o, P, N, source="the row", target="its object")
    _, by_key, _ = dataset_grasp(out, str(row["object_key"])[:8], "antipodal", rank=1)
    assert by_key["task"] == "antipodal" and by_key["rank"] == 1
    with pytest.raises(InvalidInputError, match="no grasps of task 'plan:3'; it has"):
        dataset_grasp(out, "box1.stl", "plan:3")
    with pytest.raises(InvalidInputError, match="no grasp of rank 7"):
        dataset_grasp(out, "box1.stl", "antipodal", rank=7)
    with pytest.raises(InvalidInputError, match="no object match"):
        dataset_grasp(out, "nothing.stl")
    pytest.importorskip("plotly", reason="pages need the viz extra")
    page = tmp_path / "row.html"
    assert main(["view", str(out), "--object", "box0.stl", "--task", "antipodal", "--html", str(page)]) == 0
    assert page.stat().st_size > 10_000
    assert main(["view", str(out), "--object", "box0.stl", "--repair", "--html", str(page)]) != 0
    (folder / "box0.stl").write_bytes((folder / "box1.stl").read_bytes())  # the file changed since
    with pytest.raises(InvalidInputError, match="changed since it was labelled"):
        dataset_grasp(out, "box0.stl")


def _decide(r):
    P, N = np.array(r["points"].tolist()), np.array(r["normals"].tolist())
    kw = {"torque_reference": np.asarray(r["torque_reference"]), "torque_scale": r["torque_scale"]}
    if str(r["cone"]).startswith("pyramid"):
        kw["cone"] = r["cone"]
    if r["model"] == "soft":
        kw.update(model="soft", torsion=r["torsion"])
    return pd.force_closure(P, N, r["mu"], **kw)


def test_negatives_and_robustness_labels(tmp_path):
    """Each negative fails as its reason says (decided again); positives have consistent robustness labels."""
    folder = _objects(tmp_path, n=2)
    out = tmp_path / "ds"
    opts = DatasetOptions(tasks=("grips", "plan:3", "antipodal"), top=2, evaluations=300, negatives=2,
                          robust=16)
    s = build_dataset([folder], out, opts, workers=1)
    assert s.done == 2
    objects, g = read_dataset(out)
    for (key, task), grp in g.groupby(["object_key", "task"]):
        assert (grp.label == "negative").sum() == 2 * (grp.label == "positive").sum(), (key, task)
    neg, pos = g[g.label == "negative"], g[g.label == "positive"]
    assert set(neg.reason) <= {"no_equilibrium", "not_closure"}
    assert set(neg.sampling) == {"near_miss", "random"}
    assert pos.reason.isna().all() and set(pos.sampling) == {"synthesis"}
    radius = dict(zip(objects.object_key, objects.largest_radius, strict=True))
    for _, r in neg.iterrows():
        c = _decide(r)
        fails = not c.equilibrium if r.task == "grip:equilibrium" else not c.closure
        assert fails, r.task
        assert (r.reason == "no_equilibrium") == (not c.equilibrium)
        assert r.epsilon == 0.0 and r.forces is None
        assert r.robust_epsilon is None or np.isnan(r.robust_epsilon)
        if r.sampling == "near_miss":  # a positive's fingers, moved by less than the object's size
            same = (pos.object_key == r.object_key) & (pos.task == r.task) & (pos["rank"] == r.source_rank)
            src = pos[same]
            assert len(src) == 1
            moved = np.array(r.points.tolist()) - np.array(src.iloc[0].points.tolist())
            moved = np.linalg.norm(moved, axis=1)
            assert moved.max() < radius[r.object_key]
    # near misses are walked back to just past the closure boundary: their margins sit nearer zero
    near = neg[neg.sampling == "near_miss"].margin.abs().median()
    far = neg[neg.sampling == "random"].margin.abs().median()
    assert near < far, (near, far)
    for _, r in pos.iterrows():
        assert 0 <= r.robust_q05 <= r.robust_q25 <= r.robust_q50 and 0 <= r.robust_closure <= 1
        assert 0 <= r.robust_epsilon
        if r.force_closure:
            assert 0 <= r.mu_min <= r.mu + 1e-12 and r.com_radius > 0
            if r.model != "soft":
                assert len(r.contact_radius) == r.fingers and min(r.contact_radius) >= 0


def test_a_certified_grasp_that_physics_drops_is_a_negative(tmp_path, monkeypatch):
    """With the verify task, a positive whose simulation fails becomes a fails_physics negative."""
    from polydactyl import physics

    class Dropped:
        holds = False

        def counts(self):
            return {"held": 0, "escaped": 3}

    monkeypatch.setattr(physics, "verify", lambda o, doc: Dropped())
    box = tmp_path / "box.stl"
    import trimesh

    trimesh.creation.box(extents=(0.06, 0.04, 0.03)).export(box)
    res = label_object(box, DatasetOptions(tasks=("grips", "verify"), negatives=1))
    rows = res["grasps"]
    verified = [r for r in rows if r["verify_holds"] is not None]
    assert verified and all(r["label"] == "negative" and r["reason"] == "fails_physics" for r in verified)
    # the sampled negatives are not simulated
    assert all(r["verify_holds"] is None for r in rows if r["sampling"] != "synthesis")


def test_bad_negative_and_robust_options_are_refused():
    with pytest.raises(InvalidInputError, match="negatives"):
        DatasetOptions(negatives=-1)
    with pytest.raises(InvalidInputError, match="robust"):
        DatasetOptions(robust=True)
