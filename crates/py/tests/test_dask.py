"""Pickled models and rigidtree.dask on a local multi-process Dask cluster.

The pickle test needs only rigidtree; the others skip unless dask[dataframe], distributed,
pandas and pyarrow are installed (``pip install "./crates/py[dask]"``).
"""

from __future__ import annotations

import os
import pickle
import signal
import time

import numpy as np
import pytest

import rigidtree

from conftest import HOAP3_URDF, random_states

FILES = 50
ROWS = 200  # a multiple of 8 (the SIMD lane width): partitioned results are bit-identical


def _rnea_on(model, n=64, seed=7):
    q, qd, qdd = random_states(model, n, seed)
    return model.rnea(q, qd, qdd), (q, qd, qdd)


@pytest.mark.parametrize(
    "make",
    [
        *[(lambda n=n: rigidtree.Model.builtin(n)) for n in ["hoap3-upper", "hoap3-right", "hoap3-left", "hoap3"]],
        lambda: rigidtree.Model.from_urdf(HOAP3_URDF, root="R_FOOT", lock={"L_LFE_L_KN_joint": 0.3}),
        lambda: rigidtree.Model.from_urdf(HOAP3_URDF, root="L_FOOT", lock={"R_LFE_R_KN_joint": -0.2},
                                          gravity=[0.1, 0.0, -9.7]),
    ],
    ids=["hoap3-upper", "hoap3-right", "hoap3-left", "hoap3", "urdf-R_FOOT-lock", "urdf-L_FOOT-lock-gravity"],
)
def test_pickle_round_trip_is_bitwise(make):
    m = make()
    m2 = pickle.loads(pickle.dumps(m, protocol=pickle.HIGHEST_PROTOCOL))
    assert m2 is not m
    assert (m2.dof, m2.root, m2.joint_names, m2.link_names) == (m.dof, m.root, m.joint_names, m.link_names)
    np.testing.assert_array_equal(m2.gravity, m.gravity)
    assert m2.total_mass == m.total_mass
    tau, (q, qd, qdd) = _rnea_on(m)
    assert np.array_equal(m2.rnea(q, qd, qdd), tau)  # batch, bit for bit
    assert np.array_equal(m2.rnea(q[3], qd[3], qdd[3]), m.rnea(q[3], qd[3], qdd[3]))
    assert np.array_equal(m2.forward_dynamics(q, qd, tau), m.forward_dynamics(q, qd, tau))
    # twice pickled is still the same
    m3 = pickle.loads(pickle.dumps(m2))
    assert np.array_equal(m3.rnea(q, qd, qdd), tau)


# --------------------------------------------------------------------------------------------
# rigidtree.dask


@pytest.fixture(scope="module")
def dd():
    pytest.importorskip("pandas")
    pytest.importorskip("pyarrow")
    return pytest.importorskip("dask.dataframe")


@pytest.fixture(scope="module")
def rd(dd):
    import rigidtree.dask as rd

    return rd


@pytest.fixture(scope="module")
def right():
    return rigidtree.Model.builtin("hoap3-right")


@pytest.fixture(scope="module")
def files(tmp_path_factory, right):
    """FILES trajectory CSV files of ROWS random hoap3-right states; returns (dir, Q, QD, QDD, T)."""
    d = tmp_path_factory.mktemp("trajectories")
    qs, qds, qdds, ts = [], [], [], []
    for k in range(FILES):
        q, qd, qdd = random_states(right, ROWS, seed=1000 + k)
        t = np.arange(ROWS) * 0.005
        tr = rigidtree.Trajectory.from_quantities(right, time=t, q=q, qd=qd, qdd=qdd)
        rigidtree.write_trajectory(d / f"run-{k:03d}.csv", tr)
        qs.append(q), qds.append(qd), qdds.append(qdd), ts.append(t)
    return d, np.vstack(qs), np.vstack(qds), np.vstack(qdds), np.concatenate(ts)


def _sorted(pdf):
    return pdf.sort_values(["trajectory", "time"], kind="stable").reset_index(drop=True)


def _check_tau(pdf, right, files):
    _, Q, QD, QDD, T = files
    pdf = _sorted(pdf)
    assert len(pdf) == FILES * ROWS
    assert not pdf.duplicated(["trajectory", "time"]).any()
    assert list(pdf["trajectory"].unique()) == [f"run-{k:03d}" for k in range(FILES)]
    np.testing.assert_array_equal(pdf["time"].to_numpy(), T)
    tau = pdf[[f"tau:{j}" for j in right.joint_names]].to_numpy()
    expected = right.inverse_dynamics(Q, QD, QDD)  # one single-process call on the concatenation
    assert tau.dtype == np.float64
    assert np.array_equal(tau, expected), np.abs(tau - expected).max()


def test_read_trajectories_csv_and_parquet(rd, dd, files, right, tmp_path):
    d, Q, *_ = files
    df = rd.read_trajectories(str(d / "*.csv"))
    assert df.npartitions == FILES
    assert list(df.columns[:1]) == ["time"] and df.columns[-1] == "trajectory"
    part = df.get_partition(7).compute(scheduler="sync")
    assert len(part) == ROWS and set(part["trajectory"]) == {"run-007"}
    np.testing.assert_array_equal(part[[f"q:{j}" for j in right.joint_names]].to_numpy(), Q[7 * ROWS:8 * ROWS])
    # list of paths; directory; Parquet written back and read again
    small = rd.read_trajectories([d / "run-001.csv", d / "run-002.csv"])
    assert small.npartitions == 2
    out = rd.write_parquet(small, tmp_path / "pq")
    assert [os.path.basename(p) for p in out] == ["part-00000.parquet", "part-00001.parquet"]
    back = rd.read_trajectories(tmp_path / "pq").compute(scheduler="sync")
    ref = small.compute(scheduler="sync")
    assert list(back.columns) == list(ref.columns)
    np.testing.assert_array_equal(back.drop(columns="trajectory").to_numpy(), ref.drop(columns="trajectory").to_numpy())
    assert list(back["trajectory"]) == list(ref["trajectory"])
    # a Parquet file without id column gets its stem
    ref.drop(columns="trajectory").to_parquet(tmp_path / "plain.parquet")
    plain = rd.read_trajectories(tmp_path / "plain.parquet").compute(scheduler="sync")
    assert set(plain["trajectory"]) == {"plain"}
    with pytest.raises(FileNotFoundError):
        rd.read_trajectories(str(tmp_path / "nothing-*.csv"))


def test_dynamics_local_scheduler(rd, files, right, tmp_path):
    d, Q, QD, QDD, T = files
    df = rd.read_trajectories(str(d / "*.csv"))
    tau = rd.inverse_dynamics(df, right)
    assert list(tau.columns) == ["time", "trajectory"] + [f"tau:{j}" for j in right.joint_names]
    result = tau.compute(scheduler="threads")
    _check_tau(result, right, files)
    # forward dynamics of the written-back torques (with q, qd passed through) recovers the
    # single-process qdd exactly
    state = [c for c in df.columns if c.startswith(("q:", "qd:"))]
    with_state = rd.inverse_dynamics(df, right, passthrough=["time", "trajectory", *state])
    rd.write_parquet(with_state, tmp_path / "tau")
    both = rd.read_trajectories(tmp_path / "tau")
    assert both.npartitions == FILES
    TAU = right.inverse_dynamics(Q, QD, QDD)
    for method in ["aba", "crba"]:
        qdd = _sorted(rd.forward_dynamics(both, right, method=method).compute(scheduler="threads"))
        expected = right.forward_dynamics(Q, QD, TAU, method=method)
        got = qdd[[f"qdd:{j}" for j in right.joint_names]].to_numpy()
        assert np.array_equal(got, expected)
        np.testing.assert_allclose(got, QDD, atol=1e-6)


def test_errors(rd, files, right, dd):
    import pandas as pd

    d = files[0]
    df = rd.read_trajectories([d / "run-000.csv"])
    with pytest.raises(KeyError, match="tau:"):
        rd.forward_dynamics(df, right)
    with pytest.raises(ValueError, match="method"):
        rd.forward_dynamics(df, right, method="rk4")
    with pytest.raises(TypeError, match="Model"):
        rd.inverse_dynamics(df, "hoap3-right")
    empty = dd.from_pandas(df.compute().iloc[:0], npartitions=1)
    assert len(rd.inverse_dynamics(empty, right).compute()) == 0
    # a file whose columns differ fails its partition
    pd.DataFrame({"time": [0.0], "q:x": [1.0]}).to_parquet(d.parent / "odd.parquet")
    mixed = rd.read_trajectories([d / "run-000.csv", d.parent / "odd.parquet"])
    with pytest.raises(ValueError, match="columns differ"):
        mixed.compute(scheduler="sync")


# --------------------------------------------------------------------------------------------
# A real multi-process cluster


@pytest.fixture(scope="module")
def client(dd):
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        silence_logs=40,
        # each worker's rayon pool would otherwise use every core; 2 workers share 2 cores
        env={"RAYON_NUM_THREADS": "1"},
    )
    c = distributed.Client(cluster, timeout=60)
    c.wait_for_workers(2, timeout=60)
    yield c
    c.close()
    cluster.close(timeout=30)


def _slow(pdf, seconds):
    time.sleep(seconds)
    return pdf


def test_distributed_matches_single_process(rd, client, files, right):
    d = files[0]
    df = rd.read_trajectories(str(d / "*.csv"))
    tau = rd.inverse_dynamics(df, right)
    import distributed

    with distributed.get_task_stream(client) as stream:
        result = client.compute(tau).result(timeout=120)
    _check_tau(result, right, files)
    assert len({t["worker"] for t in stream.data}) == 2  # both worker processes took part


def test_worker_killed_mid_computation(rd, client, files, right):
    d = files[0]
    df = rd.read_trajectories(str(d / "*.csv"))
    slow = df.map_partitions(_slow, 0.1, meta=df._meta)  # ~2.5 s of work on 2 workers
    tau = rd.inverse_dynamics(slow, right)
    pids = client.run(os.getpid)
    futures = client.compute(tau.to_delayed())
    victim = sorted(pids)[0]
    deadline = time.monotonic() + 60
    # wait until some partitions are done (results held in worker memory, some on the victim)
    # and the victim is running a task
    while True:
        done = sum(f.done() for f in futures)
        who = client.who_has(futures)
        held = sum(victim in ws for ws in who.values())
        busy = client.processing().get(victim, ())
        if done >= 10 and held >= 1 and busy:
            break
        assert time.monotonic() < deadline, "the computation did not reach the kill point"
        time.sleep(0.02)
    assert done < FILES  # killed in the middle
    os.kill(pids[victim], signal.SIGKILL)
    import distributed
    import pandas as pd

    distributed.wait(futures, timeout=120)
    parts = client.gather(futures)

    result = pd.concat(parts)
    _check_tau(result, right, files)
    # the victim is really gone (the nanny started a replacement at another address)
    assert victim not in client.scheduler_info()["workers"]


def test_import_error_names_the_extra():
    """Without Dask, importing rigidtree.dask works and the first call says what to install."""
    import subprocess
    import sys

    code = (
        "import sys; sys.modules['dask'] = None\n"
        "import rigidtree.dask as rd\n"
        "try:\n"
        "    rd.read_trajectories('x.csv')\n"
        "except ImportError as e:\n"
        "    print(e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert 'pip install "./crates/py[dask]"' in out.stdout
