"""The long work on a real dask cluster (tanspace/cluster.py): a scheduler and two worker
processes started here on localhost over tcp, as a user starts them by hand; jobs run
through them give what they give here, an interrupt stops the tools below every worker and
leaves none running, a worker killed mid-job has its job run again on the other, and an
address where no scheduler answers is one line and exit 2."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import cloudpickle
import numpy as np
import pytest
from processes import processes

from tanspace import cluster
from tanspace.model.spec import DEFAULT, Spec
from tanspace.registry import DESIGNS
from tanspace.report.docs import ROOT

DASK = str(Path(sys.executable).parent / "dask")
# this module's job functions travel to the workers by value (tests/ is not a package they
# import): dask pickles by reference first, so a job here is a lambda, which only cloudpickle takes
cloudpickle.register_pickle_by_value(sys.modules[__name__])


@pytest.fixture(scope="module")
def scheduler(tmp_path_factory):
    """tcp://127.0.0.1:PORT of a scheduler with two single-threaded workers (each its own
    process, under a nanny that restarts it), started from the repository's root."""
    folder = tmp_path_factory.mktemp("dask")
    info = folder / "scheduler.json"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    procs = [
        subprocess.Popen(
            [DASK, "scheduler", "--host", "127.0.0.1", "--port", "0", "--scheduler-file", str(info), "--no-dashboard"],
            cwd=ROOT,
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    ]
    deadline = time.monotonic() + 60
    while not info.exists() and time.monotonic() < deadline:
        time.sleep(0.2)
    for _ in range(2):
        procs.append(
            subprocess.Popen(
                [DASK, "worker", "--scheduler-file", str(info), "--nthreads", "1", "--no-dashboard"],
                cwd=ROOT,
                env=env,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
            )
        )
    from distributed import Client

    client = Client(scheduler_file=str(info), timeout="30s")
    client.wait_for_workers(2, timeout=60)
    address = client.scheduler.address
    client.close()
    yield address
    # the scheduler told to close takes its workers with it in about 2 s; SIGTERM, which
    # follows for whatever is left, keeps each worker's nanny closing for 8 s
    try:
        with Client(address, timeout="10s") as closing:
            closing.shutdown()
    except (OSError, TimeoutError):
        pass
    # so the shutdown gets its 2 s before any SIGTERM (sent at once, it cost 8 s a run)
    deadline = time.monotonic() + 10
    for p in procs:
        try:
            p.wait(timeout=max(deadline - time.monotonic(), 0.1))
        except subprocess.TimeoutExpired:
            pass
    for p in reversed(procs):
        if p.poll() is None:
            p.terminate()
    for p in procs:
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()


def _outputs(name: str, seed: int) -> np.ndarray:
    """A core's bit-exact outputs on random unit vectors: a model run of the sweep's kind."""
    d = DESIGNS[name]
    rng = np.random.default_rng(seed)
    a, n = rng.normal(size=(2000, 3)), rng.normal(size=(2000, 3))
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    return np.asarray(d.outputs(d.blocks_of(DEFAULT, A=a, N=n), DEFAULT))


def test_jobs_through_two_workers_give_what_they_give_here(scheduler):
    """The quick report's accuracy sweep (its model runs, a job a row) and a Yosys run
    through the two workers: the same rows, bit for bit, and the same cells as here."""
    from tanspace.report.measure import sweep_rows
    from tanspace.synth.ecp5 import synthesize_module

    jobs = [("pipe", 1), ("robust_u", 2), ("tbn", 3), ("fig2", 4)]
    with cluster.connect(scheduler, 2) as client:
        got = cluster.run_jobs(client, lambda name, seed: _outputs(name, seed), jobs, [f"model {n}" for n, _ in jobs])
        rows = sweep_rows("quick", client)
        cells = cluster.run_jobs(
            client, synthesize_module, [("f9_axis_swap", ["f9_axis_swap.v"], {"W": 16})], ["axis swap"]
        )
        workers = client.run(os.getpid)
    assert len(set(workers.values())) == 2
    for (name, seed), out in zip(jobs, got, strict=True):
        np.testing.assert_equal(out, _outputs(name, seed))
    here = sweep_rows("quick")
    # as text: a NaN figure (a band with no vectors) is equal to itself there
    assert json.dumps({d: [r.to_json() for r in v] for d, v in rows.items()}) == json.dumps(
        {d: [r.to_json() for r in v] for d, v in here.items()}
    )
    assert len(here) > 3 and all(r.render for r in here["f9"])
    assert cells == [synthesize_module("f9_axis_swap", ["f9_axis_swap.v"], {"W": 16})]


def test_gate_counts_through_two_workers_are_the_counts_made_here(scheduler):
    """The report's CMOS gate counts as jobs (its cores' and its fits' winners'): a count
    made on a worker (its kept result removed first) is the count made here, and two jobs
    counting one design at once (the report's core and a fit's winner) give one count."""
    from tanspace.registry import get_design
    from tanspace.synth.cmos import gate_count, gate_job
    from tanspace.synth.ecp5 import work_dir

    spec = Spec(width=10, rom_addr_bits=6)
    here = gate_count(get_design("pipe"), spec, force=True)
    (work_dir(get_design("pipe"), spec) / "cmos_result.json").unlink()
    with cluster.connect(scheduler, 2) as client:
        there = cluster.start_jobs(client, gate_job, [("pipe", spec), ("pipe", spec)], ["a", "b"]).results()
    assert [t.cached for t in there].count(False) == 1
    for t in there:
        a, b = t.to_json(), here.to_json()
        for what in ("seconds", "cached"):
            a.pop(what), b.pop(what)
        assert a == b


@pytest.mark.sim
def test_render_bands_through_two_workers_are_the_bands_drawn_here(scheduler, tmp_path, monkeypatch, capsys):
    """tanspace render --scheduler: each band's RTL run a job on the workers (several
    bands at once, out of order), the same images and statistics as the bands run here."""
    from PIL import Image

    import tanspace.render.run as run
    from tanspace.cli import main

    monkeypatch.setattr(run, "BAND_PIXELS", 300)  # a 40x36 sphere in 8 bands
    args = ["render", "--scene", "sphere", "--variant", "pipe", "--sim", "verilator", "--size", "40x36"]
    timing = {"wall_s", "pixels_per_s", "rtl_sim_s"}
    got = {}
    for where in ("threads", scheduler):
        assert main([*args, "--out", str(tmp_path), "--name", where.replace("/", "_"), "--scheduler", where]) == 0
        d = tmp_path / where.replace("/", "_") / "sphere"
        stats = {k: v for k, v in json.loads((d / "stats.json").read_text()).items() if k not in timing}
        got[where] = stats, {n: np.asarray(Image.open(d / f"{n}.png")) for n in (*run.IMAGES, "mask")}
    assert f"each band's RTL run a job on {scheduler} (2 workers)" in capsys.readouterr().err
    (here, here_images), (there, there_images) = got["threads"], got[scheduler]
    assert there == here and here["mismatches"] == 0
    for name, img in here_images.items():
        np.testing.assert_equal(there_images[name], img, err_msg=name)


# LONG=1 only: a design's Yosys and six nextpnr runs, twice (about two minutes)
if os.environ.get("LONG", "0") not in ("", "0"):

    def test_a_design_synthesised_through_two_workers_is_the_one_made_here(scheduler):
        """make synth's job graph (a Yosys job, then a job per nextpnr run, spread over the
        two workers) gives the result the serial path gives: the same cells, Fmax per seed
        and critical paths."""
        from tanspace.synth.ecp5 import synthesize_many

        spec = Spec(width=10, rom_addr_bits=6)
        with cluster.connect(scheduler, 2) as client:
            (there,) = synthesize_many([("pipe", spec, "core")], force=True, client=client)
        (here,) = synthesize_many([("pipe", spec, "core")], force=True, scheduler=cluster.THREADS)
        assert not there.cached and not here.cached
        a, b = there.to_json(), here.to_json()
        a.pop("seconds"), b.pop("seconds")
        assert a == b


_CLIENT = """
import sys
from tanspace import cluster, exits, procs
def main():
    with cluster.connect(sys.argv[1], 2) as client:
        print("submitted", flush=True)
        cluster.run_jobs(client, procs.run, [(["sleep", "312"],), (["sleep", "312"],)], ["a", "b"])
    return 0
sys.exit(exits.guarded("client", main))
"""


def test_an_interrupt_stops_the_tools_below_every_worker(scheduler):
    # Ctrl-C's default restored: a pytest-xdist worker ignores SIGINT, and its children inherit that
    client = subprocess.Popen(
        [sys.executable, "-c", _CLIENT, scheduler],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    assert client.stdout.readline().strip() == "submitted"
    deadline = time.monotonic() + 60
    while len(processes("sleep 312")) < 2 and time.monotonic() < deadline:
        time.sleep(0.2)
    assert len(processes("sleep 312")) == 2, "the two jobs did not start on the two workers"
    client.send_signal(signal.SIGINT)
    _, err = client.communicate(timeout=90)  # the cleanup is bounded by cluster.CLOSE_S
    assert client.returncode == 130 and err.strip().splitlines()[-1] == "client: interrupted", err
    deadline = time.monotonic() + 15
    while processes("sleep 312") and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not processes("sleep 312"), "a tool below a worker outlived the interrupt"


def test_a_worker_killed_mid_job_has_its_job_run_again(scheduler, tmp_path):
    from tanspace import procs

    starts = tmp_path / "starts"  # the job writes a line each time it starts: two, once it was run again
    job = ["sh", "-c", f"echo start >> {starts}; exec sleep 3.25"]
    with cluster.connect(scheduler, 2) as client:
        fut = client.submit(procs.run, job, pure=False, key=f"sleep-{time.time()}")
        deadline, running = time.monotonic() + 60, {}
        while not (running and processes("sleep 3.25")) and time.monotonic() < deadline:
            running = {w: keys for w, keys in client.processing().items() if fut.key in keys}
            time.sleep(0.1)
        assert running, "the job never started"
        (worker,) = running
        pid = client.run(os.getpid, workers=[worker])[worker]
        os.kill(pid, signal.SIGKILL)
        res = fut.result(timeout=120)
    assert res.returncode == 0
    assert starts.read_text().splitlines() == ["start", "start"], "the killed job was not run again"


def test_no_scheduler_there_is_one_line_and_exit_2():
    res = subprocess.run(
        [sys.executable, "-m", "tanspace.cli", "synth", "--variant", "pipe", "--scheduler", "tcp://127.0.0.1:9"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2 and len(lines) == 1 and "no dask scheduler answers there" in lines[0], res.stderr
