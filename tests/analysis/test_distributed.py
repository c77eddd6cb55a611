"""Sweeps on a Dask cluster (issue 17): bit-identical to the local sweep,
resumable after a killed client, unharmed by a killed worker.

Every cluster here is ``LocalCluster(n_workers=2, threads_per_worker=1,
processes=True)``, or the command line's ``--dask local:2`` (the same).
The grids are small but mixed: some designs have NaN metrics and flags
(no third peak before the end of a 4 s run, at zeta 0.9), others not, so
that an identity test also compares NaN positions.
"""

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

import halfcar as hc
from halfcar import cli
from halfcar.analysis import distributed as dist
from halfcar.analysis.cluster_sweep import SweepChunks, sweep_fingerprint
from halfcar.analysis.sweep import METRICS, sweep

from ..conftest import corner_car

distributed = pytest.importorskip("distributed")

ROOT = Path(__file__).resolve().parents[2]
SPEEDS = np.linspace(5.0, 120.0, 13) / 3.6
RATIOS = np.linspace(0.6, 3.0, 11)
THIRD = ("zeta", [0.3, 0.9])
DURATION = 4.0


# One worker takes the module: one cluster (the fixture), not one per worker
# (pyproject: --dist loadgroup).
pytestmark = pytest.mark.xdist_group("dask")


def local_sweep(**kw):
    kw.setdefault("progress", False)
    return sweep(corner_car(), hc.Step(0.05), SPEEDS, RATIOS, third=THIRD, duration=DURATION,
                 **kw)


def assert_same_sweep(a, b):
    """Every grid equal bit for bit (NaN where NaN), status and flags too."""
    for key in METRICS:
        assert a.metrics[key].dtype == b.metrics[key].dtype
        assert np.array_equal(a.metrics[key], b.metrics[key], equal_nan=True), key
        assert np.array_equal(np.isnan(a.metrics[key]), np.isnan(b.metrics[key])), key
    assert a.status.dtype == b.status.dtype and np.array_equal(a.status, b.status)
    assert a.flags.dtype == b.flags.dtype and np.array_equal(a.flags, b.flags)
    for key in ("speeds", "stiffness_ratios", "third_values"):
        assert np.array_equal(getattr(a, key), getattr(b, key), equal_nan=True)
    assert a.third_name == b.third_name


@pytest.fixture(scope="module")
def reference():
    # First, in this process: it compiles the kernels (or loads them) and
    # fills numba's cache, which the workers then load instead of compiling.
    ref = local_sweep()
    flagged = ref.flags != 0
    assert flagged.any() and (~flagged).any()  # a mixed grid: the test compares NaNs
    assert np.isnan(ref.metrics["residual_pitch_rms"]).any()
    assert np.isfinite(ref.metrics["residual_pitch_rms"]).any()
    return ref


@pytest.fixture(scope="module")
def client(reference):
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as cluster, \
            distributed.Client(cluster) as c:
        yield c


# ------------------------------------------------ evaluate and optimize

def _evaluation_inputs():
    mf, mr = hc.corner_masses(1500.0, 1.144, 1.456)
    car = hc.Vehicle(1500.0, 1.144, 1.456, hc.Suspension.from_ride(1.0, 0.5, mf, 0.0),
                     hc.Suspension.from_ride(1.2, 0.5, mr, 0.0), dynamic_index=1.0)
    ratios = np.linspace(0.7, 2.2, 23)
    ratios[5] = -1.0   # a design that cannot be built: a status, on the cluster too
    return car, {"vehicle.rear.stiffness_ratio": ratios,
                 "vehicle.rear.damper.damping_ratio": np.linspace(0.2, 0.8, 23)}


@pytest.mark.parametrize("chunk_size", [None, 4])
def test_evaluate_on_the_cluster_is_bit_identical(client, chunk_size):
    car, variables = _evaluation_inputs()
    metrics = ["residual_pitch_rms", "sync_time_error", "seat_wk_rms", "travel_max_rear"]
    local = hc.evaluate(car, hc.Step(0.05), 8.0, variables, metrics, duration=4.0)
    remote = hc.evaluate(car, hc.Step(0.05), 8.0, variables, metrics, duration=4.0,
                         client=client, chunk_size=chunk_size)
    assert remote.values.tobytes() == local.values.tobytes()
    assert np.array_equal(remote.status, local.status) and remote.status[5] == -1
    assert remote.messages == local.messages and "stiffness" in remote.messages[5]


def test_optimize_on_the_cluster_equals_the_local_optimisation(client):
    car, _ = _evaluation_inputs()
    kwargs = dict(variables={"vehicle.rear.stiffness_ratio": (0.8, 1.6)},
                  objective="residual_pitch_rms", seed=3, maxiter=4, popsize=6,
                  polish=False, duration=5.0)
    local = hc.optimize(car, hc.Step(0.05), 8.0, **kwargs)
    remote = hc.optimize(car, hc.Step(0.05), 8.0, client=client, **kwargs)
    assert remote.variables == local.variables and remote.objective == local.objective
    assert np.array_equal(remote.designs, local.designs)
    assert np.array_equal(remote.values, local.values, equal_nan=True)


# ---------------------------------------------------------------- identity

@pytest.mark.parametrize("chunk_size, writer", [
    (None, "workers"),   # default: whole rows of speeds
    (7, "workers"),      # splits rows: a partial first and last row in most chunks
    (143, "client"),     # 11 rows, and the client writes the chunks
    (10_000, "workers"),  # one chunk larger than the sweep
])
def test_cluster_sweep_is_bit_identical_to_the_local_one(reference, client, tmp_path,
                                                         chunk_size, writer):
    store = dist.ChunkStore(tmp_path / "s.chunks", writer=writer)
    done = []
    result = local_sweep(client=client, store=store, chunk_size=chunk_size,
                         progress=lambda d, n, what: done.append((d, n, what)))
    assert_same_sweep(result, reference)
    n = reference.designs
    expected = -(-n // chunk_size) if chunk_size else store.chunks
    assert store.chunks == expected and store.resumed == 0
    # Progress from the futures: from 0 to all, never backwards, as the CLI's.
    assert done[0] == (0, n, "sweep") and done[-1] == (n, n, "sweep")
    assert len(done) == store.chunks + 1
    assert all(a[0] <= b[0] for a, b in zip(done, done[1:]))
    assert not store.path.exists()  # removed after the merge


def test_default_chunks_are_whole_rows(reference, client, tmp_path):
    store = dist.ChunkStore(tmp_path / "s.chunks", keep=True)
    local_sweep(client=client, store=store)
    assert store.chunk_size % SPEEDS.size == 0
    names = sorted(p.name for p in store.path.glob("chunk-*.npz"))
    assert len(names) == store.chunks
    fp = sweep_fingerprint(SweepChunks(corner_car(), hc.Step(0.05), SPEEDS, RATIOS, "zeta",
                                       np.array(THIRD[1]), DURATION, 2.0, 2.0, 0.0, True))
    assert all(name.startswith(f"chunk-{fp[:dist.NAME_DIGITS]}-") for name in names)


def test_a_complete_chunk_is_taken_from_the_store_not_run_again(reference, client, tmp_path):
    store = dist.ChunkStore(tmp_path / "s.chunks", keep=True)
    local_sweep(client=client, store=store, chunk_size=40)
    assert store.path.is_dir()
    # Plant a marked chunk: a resume must take it as it is.
    planted = store.read(40, 80)
    planted["metrics"][:] = 7.0
    store.write(40, 80, planted)
    store.chunk_path(80, 120).unlink()  # and one missing: run again
    again = dist.ChunkStore(store.path)
    result = local_sweep(client=client, store=again, resume=True, chunk_size=999)
    assert again.chunk_size == 40  # the store's own chunk size wins
    assert again.resumed == again.chunks - 1
    flat = np.stack([result.metrics[m] for m in METRICS], axis=-1).reshape(-1, len(METRICS))
    ref = np.stack([reference.metrics[m] for m in METRICS], axis=-1).reshape(-1, len(METRICS))
    assert np.all(flat[40:80] == 7.0)
    assert np.array_equal(flat[80:], ref[80:], equal_nan=True)
    assert np.array_equal(flat[:40], ref[:40], equal_nan=True)
    assert not store.path.exists()


def test_a_store_is_never_mixed_nor_cleared(reference, client, tmp_path):
    path = tmp_path / "s.chunks"
    local_sweep(client=client, store=dist.ChunkStore(path, keep=True), chunk_size=100)
    before = sorted(p.name for p in path.iterdir())
    # Without resume: refused, whatever run it holds.
    with pytest.raises(dist.ChunkStoreError, match="--resume"):
        local_sweep(client=client, store=path)
    # Another sweep (one speed changed by one ulp), resumed: refused.
    other = SPEEDS.copy()
    other[3] = np.nextafter(other[3], 1.0)
    with pytest.raises(dist.ChunkStoreError, match="different run"):
        sweep(corner_car(), hc.Step(0.05), other, RATIOS, third=THIRD, duration=DURATION,
              progress=False, client=client, store=path, resume=True)
    assert sorted(p.name for p in path.iterdir()) == before  # untouched


# ---------------------------------------------------------------- a killed worker

class SlowChunkOnce:
    """The sweep's task function, but the first run of chunk ``lo`` writes its
    pid to ``marker`` and sleeps (for the test to kill that worker then)."""

    def __init__(self, chunks, lo, marker):
        self.chunks, self.lo, self.marker = chunks, lo, str(marker)

    def __call__(self, lo, hi):
        if lo == self.lo and not os.path.exists(self.marker):
            with open(self.marker + ".tmp", "w") as f:
                f.write(str(os.getpid()))
            os.replace(self.marker + ".tmp", self.marker)
            time.sleep(60)
        return self.chunks(lo, hi)


def test_a_worker_killed_mid_task_still_gives_identical_results(reference, client, tmp_path):
    chunks = SweepChunks(corner_car(), hc.Step(0.05), SPEEDS, RATIOS, "zeta",
                         np.array(THIRD[1]), DURATION, 2.0, 2.0, 0.0, True)
    marker = tmp_path / "running"
    task = SlowChunkOnce(chunks, 52, marker)
    pids = set(client.run(os.getpid).values())
    out = {}

    def run():
        try:
            out["merged"] = dist.map_chunks(client, task, chunks.n_designs, 26,
                                            dist.ChunkStore(tmp_path / "s.chunks"),
                                            "killed-worker-test", retries=0)
        except BaseException as err:  # pragma: no cover - reported below
            out["error"] = err

    thread = threading.Thread(target=run)
    thread.start()
    deadline = time.monotonic() + 600  # a guard against a hang only
    while not marker.exists():
        assert time.monotonic() < deadline and thread.is_alive(), out
        time.sleep(0.02)
    pid = int(marker.read_text())
    assert pid in pids  # a worker process, in the middle of its task
    os.kill(pid, signal.SIGKILL)
    thread.join(600)
    assert not thread.is_alive() and "error" not in out, out
    merged = out["merged"]
    for i, key in enumerate(METRICS):
        assert np.array_equal(merged["metrics"][:, i].reshape(reference.metrics[key].shape),
                              reference.metrics[key], equal_nan=True), key
    assert np.array_equal(merged["status"].reshape(reference.status.shape), reference.status)
    assert np.array_equal(merged["flags"].reshape(reference.flags.shape), reference.flags)
    client.wait_for_workers(2, timeout=60)
    assert pid not in set(client.run(os.getpid).values())  # the nanny replaced it


# ---------------------------------------------------------------- generic layer

def test_map_chunks_checks_what_a_task_returns(client, tmp_path):
    def short(lo, hi):
        return {"x": np.zeros(hi - lo - 1)}

    with pytest.raises(ValueError, match=r"x has shape \(4,\) for \[(0, 5|5, 10)\)"):
        dist.map_chunks(client, short, 10, 5, tmp_path / "s", "fp", retries=0, warm=False)
    assert (tmp_path / "s" / "store.json").is_file()  # the store stays, for a resume
    # The chunks of a correct task merge (in a temporary store, written by the client).
    arrays = dist.map_chunks(client, lambda lo, hi: {"i": np.arange(lo, hi)}, 10, 3, None,
                             "fp2", warm=False)
    assert np.array_equal(arrays["i"], np.arange(10))


def test_fingerprint_is_exact_and_canonical():
    car = corner_car()
    a = dist.fingerprint(("s", car, hc.Step(0.05), np.array([1.0, 2.0]), {"b": 1, "a": None}))
    b = dist.fingerprint(("s", corner_car(), hc.Step(0.05), np.array([1.0, 2.0]),
                          {"a": None, "b": 1}))
    assert a == b and len(a) == 64
    assert dist.fingerprint(np.array([1.0, np.nextafter(2.0, 3.0)])) != \
        dist.fingerprint(np.array([1.0, 2.0]))
    assert dist.fingerprint(hc.Step(0.05)) != dist.fingerprint(hc.Step(0.05, at=1e-300))
    assert dist.fingerprint(corner_car(rear_zeta=0.5)) != dist.fingerprint(
        corner_car(rear_zeta=0.5 + 1e-15))
    road = hc.Profile([0.0, 1.0, 2.0], [0.0, 0.01, 0.0])
    assert dist.fingerprint(road) == dist.fingerprint(hc.Profile([0.0, 1.0, 2.0],
                                                                 [0.0, 0.01, 0.0]))
    with pytest.raises(TypeError, match="cannot encode a set"):
        dist.fingerprint({1, 2})


def test_chunk_blocks_cover_each_range_once():
    chunks = SweepChunks(corner_car(), hc.Step(0.05), SPEEDS, RATIOS, "zeta",
                         np.array(THIRD[1]), DURATION, 2.0, 2.0, 0.0, True)
    s, n = SPEEDS.size, chunks.n_designs
    for lo, hi in [(0, n), (0, 1), (5, 7), (5, 13), (12, 14), (13, 26), (7, 200), (n - 3, n)]:
        flat = [r * s + j for r0, r1, j0, j1 in chunks.blocks(lo, hi)
                for r in range(r0, r1) for j in range(j0, j1)]
        assert flat == list(range(lo, hi)), (lo, hi)


def test_default_chunk_size():
    assert dist.default_chunk_size(10**6, 2, row=1000) == 16000
    assert dist.default_chunk_size(10**8, 1, row=1000) == 50000
    assert dist.default_chunk_size(100, 4, row=13) == 100  # all of it, one chunk
    assert dist.default_chunk_size(5000, 64, row=10**6) == 2000  # parts of one row
    # Large clusters: tasks of at least 25 designs per worker (the scheduler keeps up).
    assert dist.default_chunk_size(10**8, 1000, row=1000) == 25000
    assert dist.default_chunk_size(10**10, 10000, row=1000) == 250000


# ---------------------------------------------------------------- command line

SCENARIO = """name = "dk"
[vehicle]
mass = 1500.0
a1 = 1.144
a2 = 1.456
dynamic_index = 1.0
[vehicle.front]
frequency = 1.0
damper = { kind = "ideal", damping_ratio = 0.5 }
[vehicle.rear]
stiffness_ratio = 1.2339
damper = { kind = "ideal", damping_ratio = 0.5 }
[road]
type = "step"
height = 0.05
[run]
speed_kmh = 28.0
duration = 4.0
dt = 0.001
[sweep]
speed_kmh = { start = 5.0, stop = 120.0, num = %d }
stiffness_ratio = { start = 0.6, stop = 3.0, num = %d }
third = { name = "zeta", values = [0.3, 0.9] }
"""


def same_results_file(a, b):
    """Two results files hold the same data and attributes (but when they
    were made and how long it took)."""
    with h5py.File(a) as fa, h5py.File(b) as fb:
        skip = {"created", "seconds"}
        assert {k for k in fa.attrs if k not in skip} == {k for k in fb.attrs if k not in skip}
        for k in fa.attrs:
            if k not in skip:
                assert fa.attrs[k] == fb.attrs[k], k
        names_a, names_b = [], []
        fa.visit(names_a.append)
        fb.visit(names_b.append)
        assert names_a == names_b
        for name in names_a:
            x, y = fa[name], fb[name]
            assert dict(x.attrs) == dict(y.attrs), name
            if isinstance(x, h5py.Dataset):
                assert x.dtype == y.dtype and x.shape == y.shape, name
                assert np.array_equal(x[()], y[()], equal_nan=x.dtype.kind == "f"), name


def _halfcar(*args, **kw):
    return subprocess.run([sys.executable, "-m", "halfcar", *map(str, args)],
                          capture_output=True, text=True, cwd=ROOT, **kw)


@pytest.mark.slow  # about 30 s: four runs of the command, two clusters
def test_cli_client_killed_mid_sweep_then_resumed(reference, tmp_path):
    psutil = pytest.importorskip("psutil")
    scenario = tmp_path / "dk.toml"
    scenario.write_text(SCENARIO % (40, 250))  # 20 000 designs, 100 chunks of 200
    local = _halfcar("sweep", scenario, "-o", tmp_path / "local.h5", "-q")
    assert local.returncode == 0, local.stderr
    out = tmp_path / "out" / "dk.h5"
    store = tmp_path / "out" / "dk.chunks"
    log = tmp_path / "killed.log"
    with open(log, "wb") as err:
        proc = subprocess.Popen([sys.executable, "-m", "halfcar", "sweep", str(scenario), "-o",
                                 str(out), "--dask", "local:2", "--chunk-size", "200", "-q"],
                                cwd=ROOT, stdout=subprocess.DEVNULL, stderr=err)
    # A guard against a hang only: the workers load the kernels that the
    # fixture's local sweep left in numba's cache.
    deadline = time.monotonic() + 600
    children = []
    try:
        while len(list(store.glob("chunk-*.npz"))) < 3:
            if proc.poll() is not None or time.monotonic() > deadline:
                pytest.fail(f"no 3 chunks before the run ended or the deadline: "
                            f"{log.read_text(errors='replace')[-2000:]}")
            time.sleep(0.01)
        children = psutil.Process(proc.pid).children(recursive=True)
        proc.kill()  # SIGKILL: no cleanup of any kind
        proc.wait()
    finally:
        if proc.poll() is None:
            children = children or psutil.Process(proc.pid).children(recursive=True)
            proc.kill()
            proc.wait()
        # The workers notice their parent is gone and exit; end any that does not.
        _, alive = psutil.wait_procs(children, timeout=30)
        for p in alive:
            p.kill()
    assert not out.exists()
    left = len(list(store.glob("chunk-*.npz")))
    assert 3 <= left < 100
    # Without --resume the store is refused (exit 2), and left alone.
    refused = _halfcar("sweep", scenario, "-o", out, "--dask", "local:2", "-q")
    assert refused.returncode == 2 and "--resume" in refused.stderr
    assert len(list(store.glob("chunk-*.npz"))) == left
    resumed = _halfcar("sweep", scenario, "-o", out, "--dask", "local:2", "--resume", "-q")
    assert resumed.returncode == 0, resumed.stderr
    assert f"{left} taken up from" in resumed.stdout
    assert not store.exists()  # removed once the result set is published
    same_results_file(tmp_path / "local.h5", out)


@pytest.mark.slow  # a cluster of its own, started by the command
def test_cli_dask_sweep_writes_the_local_results_file(reference, tmp_path):
    scenario = tmp_path / "dk.toml"
    scenario.write_text(SCENARIO % (13, 11))
    assert cli.main(["sweep", str(scenario), "-o", str(tmp_path / "a.h5"), "-q"]) == 0
    assert cli.main(["sweep", str(scenario), "-o", str(tmp_path / "b.h5"), "-q",
                     "--dask", "local:2", "--chunk-writer", "client", "--chunk-size", "50"]) == 0
    same_results_file(tmp_path / "a.h5", tmp_path / "b.h5")
    assert not (tmp_path / "b.chunks").exists()


@pytest.mark.slow  # two optimisations, one on a cluster of its own
def test_cli_optimize_on_the_cluster_finds_the_local_optimum(reference, tmp_path):
    """`halfcar optimize --dask local:2` evaluates every batch on the cluster:
    the same designs, the same /optimum, bit for bit."""
    from halfcar.io.optimum import read_optimum

    scenario = ROOT / "scenarios" / "optimize-flat-ride.toml"
    a, b = tmp_path / "a.h5", tmp_path / "b.h5"
    assert cli.main(["optimize", str(scenario), "-o", str(a), "-q"]) == 0
    assert cli.main(["optimize", str(scenario), "-o", str(b), "-q", "--dask", "local:2"]) == 0
    ra, rb = read_optimum(a)[0], read_optimum(b)[0]
    assert ra.variables == rb.variables and ra.objective == rb.objective
    assert np.array_equal(ra.designs, rb.designs)


def test_cli_optimize_with_a_bad_cluster_exits_2_before_any_work(tmp_path, capsys):
    scenario = ROOT / "scenarios" / "optimize-flat-ride.toml"
    assert cli.main(["optimize", str(scenario), "-o", str(tmp_path / "c.h5"),
                     "--dask", "local:zero"]) == 2
    assert "--dask 'local:zero'" in capsys.readouterr().err
    assert not (tmp_path / "c.h5").exists()


@pytest.mark.parametrize("args, message", [
    (["--dask", "localhost:8786"], "--dask 'localhost:8786': not a cluster address"),
    (["--dask", "local:0"], "--dask 'local:0': N must be a whole number >= 1"),
    (["--dask", "local:two"], "--dask 'local:two'"),
    (["--dask", "tcp://host-without-port"], "--dask 'tcp://host-without-port': expected"),
    (["--dask", "nowhere/scheduler.json"], "no scheduler file there"),
    (["--resume"], "--resume: only with --dask"),
    (["--chunk-size", "10"], "--chunk-size: only with --dask"),
    (["--dask", "local:2", "--chunk-size", "0"], "--chunk-size 0: must be a whole number"),
])
def test_cli_option_errors_exit_2_naming_them(tmp_path, capsys, args, message):
    scenario = tmp_path / "dk.toml"
    scenario.write_text(SCENARIO % (3, 3))
    assert cli.main(["sweep", str(scenario), "-o", str(tmp_path / "x.h5"), *args]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "x.h5").exists() and not (tmp_path / "x.chunks").exists()


def test_cli_bad_choice_of_chunk_writer_exits_2(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["sweep", "x.toml", "--dask", "local:2", "--chunk-writer", "nobody"])
    assert exc.value.code == 2 and "--chunk-writer" in capsys.readouterr().err


def test_cli_unreachable_scheduler_exits_2(tmp_path, capsys):
    import dask

    scenario = tmp_path / "dk.toml"
    scenario.write_text(SCENARIO % (3, 3))
    with dask.config.set({"distributed.comm.timeouts.connect": "1s"}):
        code = cli.main(["sweep", str(scenario), "-o", str(tmp_path / "x.h5"),
                         "--dask", "tcp://127.0.0.1:9"])
    assert code == 2
    assert "--dask tcp://127.0.0.1:9: cannot reach the scheduler" in capsys.readouterr().err


def test_cli_existing_store_without_resume_exits_2_before_any_cluster(tmp_path, capsys):
    scenario = tmp_path / "dk.toml"
    scenario.write_text(SCENARIO % (3, 3))
    (tmp_path / "x.chunks").mkdir()
    (tmp_path / "x.chunks" / "store.json").write_text("{}")
    # An unreachable address: were it tried, the message would say so.
    assert cli.main(["sweep", str(scenario), "-o", str(tmp_path / "x.h5"),
                     "--dask", "tcp://127.0.0.1:9"]) == 2
    err = capsys.readouterr().err
    assert "x.chunks: the chunk store of an unfinished run is there" in err
    assert "--resume" in err


def test_cli_without_dask_says_what_to_install(tmp_path, capsys, monkeypatch):
    scenario = tmp_path / "dk.toml"
    scenario.write_text(SCENARIO % (3, 3))
    monkeypatch.setitem(sys.modules, "distributed", None)  # import fails as if absent
    assert cli.main(["sweep", str(scenario), "-o", str(tmp_path / "x.h5"),
                     "--dask", "local:2"]) == 2
    err = capsys.readouterr().err
    assert "--dask needs dask and distributed" in err and "pip install 'halfcar[dask]'" in err
    with pytest.raises(dist.ClusterError, match=r"pip install 'halfcar\[dask\]'"):
        local_sweep(client=object())
