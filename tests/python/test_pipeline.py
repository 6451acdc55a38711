"""Pipeline: the paper's stages one by one, composed, with snapshots; progress, Ctrl-C,
the GIL released while meshing, logging, and the wheel installing."""

import logging
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import sharpmesh
from conftest import needle, pyramid


def test_stages_one_by_one_equal_tetrahedralize_with_the_papers_steps():
    points, faces = pyramid()
    p = sharpmesh.Pipeline(points, faces)
    assert p.stage_names == list(sharpmesh.STAGES) + [sharpmesh.COARSEN_STAGE,
                                                      sharpmesh.SLIVER_STAGE] and not p.done
    reports = p.run_until("2b")
    assert [r["stage"] for r in reports] == ["0", "1a", "1b", "2a", "2b"]
    mid = p.snapshot()
    assert len(mid.points) == reports[-1]["vertices"] and mid.stats is None
    assert p.result().stats["conformity"]["after"] == "2b"
    final = p.run()
    assert p.done and final.stats["completed"] is True
    paper = sharpmesh.tetrahedralize(points, faces, strategy="paper")
    assert np.array_equal(final.points, paper.points) and np.array_equal(final.tets, paper.tets)
    with pytest.raises(RuntimeError, match="every stage has run"):
        p.step()
    with pytest.raises(sharpmesh.InputError, match="already run"):
        p.run_until("1a")


def test_a_pipeline_without_1b_and_with_halves():
    points, faces = needle(10)
    stages = ["0", "1a", "2a", "2b", "2c", "3"]
    m = sharpmesh.Pipeline(points, faces, stages=stages, split_parts=2, slivers=False).run()
    assert [s["stage"] for s in m.stats["stages"]] == stages
    assert m.stats["theorem4"]["theorem4"] is True and m.stats["conformity"]["conforms"] is True
    # No collar: on the pyramid (near the needle's 10 degrees Step 3 need not end).
    p, f = pyramid()
    no_collar = sharpmesh.Pipeline(p, f, collar="none", max_vertices=100000).run()
    assert not (no_collar.point_kinds == 3).any()
    assert (sharpmesh.Pipeline(p, f).run().point_kinds == 3).any()


def test_pipeline_refuses_stages_out_of_order():
    points, faces = pyramid()
    for stages, match in ((["1a", "0"], "out of order"), (["0", "0"], "out of order"),
                          (["0", "3", "1a"], "out of order"), (["0", "slivers", "3"], "out of order"),
                          (["0", "3", "slivers", "coarsen"], "out of order"),
                          ([], "first stage"),
                          (["1a"], "first stage"), (["0", "4"], "expected one of")):
        with pytest.raises(sharpmesh.InputError, match=match):
            sharpmesh.Pipeline(points, faces, stages=stages)
    with pytest.raises(TypeError):
        sharpmesh.Pipeline(points, faces, until="2b")


def test_pipeline_vertex_limit_and_reentry():
    points, faces = needle(5)
    p = sharpmesh.Pipeline(points, faces, max_vertices=300)
    with pytest.raises(sharpmesh.VertexLimitError) as e:
        p.run()
    assert p.done and not e.value.result.completed and len(e.value.result.points) <= 300
    with pytest.raises(RuntimeError, match="failed stage"):
        p.step()
    # A progress callable that steps its own pipeline is refused, not a crash.
    q = sharpmesh.Pipeline(points, faces, progress=lambda stage, counts: q.step())
    with pytest.raises(RuntimeError, match="running a stage"):
        q.step()


def test_an_exception_from_progress_stops_the_run():
    points, faces = needle(10)

    def progress(stage, counts):
        if stage == "1b":
            raise ZeroDivisionError("stop at 1b")
    with pytest.raises(ZeroDivisionError, match="stop at 1b"):
        sharpmesh.tetrahedralize(points, faces, progress=progress)


def test_the_gil_is_released_while_meshing():
    points, faces = needle(3)
    done = threading.Event()
    result = {}

    def work():
        result["mesh"] = sharpmesh.tetrahedralize(points, faces, threads=1)
        done.set()
    worker = threading.Thread(target=work)
    start = time.perf_counter()
    worker.start()
    ticks = 0
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    elapsed = time.perf_counter() - start
    assert len(result["mesh"].tets) > 0
    # The main thread kept running: at least a tick per 10 ms of meshing.
    assert elapsed > 0.05 and ticks > elapsed * 100, (ticks, elapsed)


INTERRUPTED = textwrap.dedent("""
    import sys, time, numpy as np, sharpmesh
    a = np.radians(1)
    points = np.array([[0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, np.cos(a), np.sin(a)]])
    faces = [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]
    seen = []
    def progress(stage, counts):
        if not seen:
            print("running", flush=True)
        seen.append(stage)
    start = time.perf_counter()
    try:
        sharpmesh.tetrahedralize(points, faces, threads=1, progress=progress)
        print("finished", flush=True)
    except KeyboardInterrupt:
        print("interrupted", flush=True)
""")


def test_ctrl_c_interrupts_a_long_run():
    child = subprocess.Popen([sys.executable, "-c", INTERRUPTED], stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "running"
        time.sleep(0.2)
        sent = time.perf_counter()
        child.send_signal(signal.SIGINT)
        out, _ = child.communicate(timeout=30)
        latency = time.perf_counter() - sent
    finally:
        if child.poll() is None:
            child.kill()
    assert out.strip() == "interrupted" and child.returncode == 0
    assert latency < 5, latency


def test_logging_goes_to_the_sharpmesh_logger(caplog):
    points, faces = pyramid()
    with caplog.at_level(logging.INFO, logger="sharpmesh"):
        sharpmesh.tetrahedralize(points, faces)
    lines = [r.getMessage() for r in caplog.records if r.name == "sharpmesh"]
    assert any(l.startswith("stage 0: ") for l in lines), lines
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="sharpmesh"):
        sharpmesh.tetrahedralize(points, faces)
    assert not [r for r in caplog.records if r.name == "sharpmesh"]


QUIET = "import sharpmesh\nm = sharpmesh.tetrahedralize(" \
        "[[0,0,0],[1,0,0],[1,1,0],[0,1,0],[0.5,0.5,1]], [[0,1,2,3],[0,1,4],[1,2,4],[2,3,4],[3,0,4]]," \
        " strategy='paper')\nprint(len(m.tets))\n"


def test_nothing_is_printed_by_default():
    r = subprocess.run([sys.executable, "-c", QUIET], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and r.stderr == "" and int(r.stdout) > 0


WHEEL = os.environ.get("SHARPMESH_WHEEL", "")


@pytest.mark.skipif(not (WHEEL and os.path.exists(WHEEL)), reason="no built wheel (SHARPMESH_WHEEL)")
def test_the_wheel_installs_and_imports(tmp_path):
    target = tmp_path / "site"
    r = subprocess.run([sys.executable, "-m", "pip", "install", "--no-index", "--no-deps",
                        "--no-build-isolation", "--target", str(target), WHEEL],
                       capture_output=True, text=True, timeout=120)
    if r.returncode != 0 and "No module named pip" in r.stderr:
        pytest.skip("pip is not installed")
    assert r.returncode == 0, r.stderr
    env = dict(os.environ, PYTHONPATH=str(target))
    r = subprocess.run([sys.executable, "-c", "import sharpmesh; print(sharpmesh.__file__); " + QUIET.split("\n", 1)[1]],
                       capture_output=True, text=True, env=env, cwd=str(tmp_path), timeout=60)
    assert r.returncode == 0, r.stderr
    where, tets = r.stdout.split()
    assert where.startswith(str(target)) and int(tets) > 0
