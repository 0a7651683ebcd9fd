#!/usr/bin/env python3
"""rigidtree vs Pinocchio from Python on the 23-DoF HOAP-3 model (not a test).

Prints a table of

* per-call time of a single-state call: ``model.rnea/crba/aba(q, ...)`` against
  ``pinocchio.rnea/crba/aba(model, data, q, ...)``;
* throughput of one batched rigidtree call on N states (default 10,000; parallel, GIL released;
  with a new result array, and into a reused ``out=``)
  against a Python loop over Pinocchio (and, for reference, a Python loop over rigidtree).

Model: ``Model.builtin("hoap3-right")`` (23 DoF, fixed at the right sole). Pinocchio loads the
same model from ``model.to_urdf()`` (``pinocchio.buildModelFromXML``); joints are mapped by name
and the two engines are checked to agree before timing.

Usage::

    python crates/py/bench/bench_vs_pinocchio.py [--states 10000] [--repeat 7]
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from typing import Callable, Optional

import numpy as np

import rigidtree

try:
    import pinocchio as pin
except ImportError:  # pragma: no cover
    pin = None



def best_time(fn: Callable[[], object], number: int, repeat: int) -> float:
    """Best of `repeat` runs of `number` calls, seconds per call."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t0) / number)
    return best


def calibrate(fn: Callable[[], object], target: float = 0.2) -> int:
    """A number of calls that takes about `target` seconds."""
    n = 1
    while True:
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        dt = time.perf_counter() - t0
        if dt > target / 10 or n > 1 << 22:
            return max(1, int(n * target / max(dt, 1e-9)))
        n *= 4


def fmt_us(s: Optional[float]) -> str:
    return "—" if s is None else f"{s * 1e6:9.2f} µs"


def fmt_rate(s: Optional[float]) -> str:
    return "—" if s is None else f"{1.0 / s / 1e6:7.3f} M/s"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--states", type=int, default=10_000, help="batch size (default 10000)")
    ap.add_argument("--repeat", type=int, default=7, help="repetitions, best taken (default 7)")
    args = ap.parse_args()
    n_states, repeat = args.states, args.repeat

    right = rigidtree.Model.builtin("hoap3-right")
    assert right.dof == 23
    rng = np.random.default_rng(0)
    lim = right.position_limits
    Q = rng.uniform(lim[:, 0], lim[:, 1], size=(n_states, 23))
    QD = rng.uniform(-1, 1, size=(n_states, 23))
    QDD = rng.uniform(-1, 1, size=(n_states, 23))
    TAU = right.rnea(Q, QD, QDD)
    m = right
    RT = "rigidtree"

    single = {
        RT: {
            "rnea": best_time(lambda: m.rnea(Q[0], QD[0], QDD[0]), calibrate(lambda: m.rnea(Q[0], QD[0], QDD[0])), repeat),
            "crba": best_time(lambda: m.crba(Q[0]), calibrate(lambda: m.crba(Q[0])), repeat),
            "aba": best_time(lambda: m.aba(Q[0], QD[0], TAU[0]), calibrate(lambda: m.aba(Q[0], QD[0], TAU[0])), repeat),
        }
    }
    r = max(3, repeat // 2)
    OUT_V, OUT_H = np.empty((n_states, m.dof)), np.empty((n_states, m.dof, m.dof))

    def scalar_batch():
        """The batch with the engine's scalar loop instead of SIMD lanes."""
        previous = rigidtree._rigidtree._batch_backend()
        rigidtree._rigidtree._batch_backend("scalar")
        try:
            return {
                "rnea": best_time(lambda: m.rnea(Q, QD, QDD), 1, r) / n_states,
                "crba": best_time(lambda: m.crba(Q), 1, r) / n_states,
                "aba": best_time(lambda: m.aba(Q, QD, TAU), 1, r) / n_states,
            }
        finally:
            rigidtree._rigidtree._batch_backend("auto" if previous != "scalar" else "scalar")

    batch = {
        RT + ", one batched call": {
            "rnea": best_time(lambda: m.rnea(Q, QD, QDD), 1, r) / n_states,
            "crba": best_time(lambda: m.crba(Q), 1, r) / n_states,
            "aba": best_time(lambda: m.aba(Q, QD, TAU), 1, r) / n_states,
        },
        RT + ", one batched call into a reused out=": {
            "rnea": best_time(lambda: m.rnea(Q, QD, QDD, out=OUT_V), 1, r) / n_states,
            "crba": best_time(lambda: m.crba(Q, out=OUT_H), 1, r) / n_states,
            "aba": best_time(lambda: m.aba(Q, QD, TAU, out=OUT_V), 1, r) / n_states,
        },
        RT + ", one batched call, scalar backend": scalar_batch(),
        RT + ", Python loop of single calls": {
            "rnea": best_time(lambda: [m.rnea(Q[k], QD[k], QDD[k]) for k in range(n_states)], 1, 3) / n_states,
            "crba": best_time(lambda: [m.crba(Q[k]) for k in range(n_states)], 1, 3) / n_states,
            "aba": best_time(lambda: [m.aba(Q[k], QD[k], TAU[k]) for k in range(n_states)], 1, 3) / n_states,
        },
    }
    if pin is not None:
        pm = pin.buildModelFromXML(right.to_urdf("hoap3_right"))
        pd = pm.createData()
        assert pm.nv == 23
        idx = {name: pm.joints[pm.getJointId(name)].idx_q for name in list(pm.names)[1:]}
        perm = np.array([idx[j] for j in right.joint_names])

        def to_pin(x):
            y = np.empty_like(x)
            y[..., perm] = x
            return np.ascontiguousarray(y)

        P, PD, PDD, PT = (to_pin(x) for x in (Q, QD, QDD, TAU))
        err = max(np.abs(pin.rnea(pm, pd, P[k], PD[k], PDD[k])[perm] - TAU[k]).max() for k in range(20))
        assert err < 1e-10, f"the engines disagree: {err}"
        pq, pqd, pqdd, ptau = P[0].copy(), PD[0].copy(), PDD[0].copy(), PT[0].copy()
        single["pinocchio"] = {
            "rnea": best_time(lambda: pin.rnea(pm, pd, pq, pqd, pqdd), calibrate(lambda: pin.rnea(pm, pd, pq, pqd, pqdd)), repeat),
            "crba": best_time(lambda: pin.crba(pm, pd, pq), calibrate(lambda: pin.crba(pm, pd, pq)), repeat),
            "aba": best_time(lambda: pin.aba(pm, pd, pq, pqd, ptau), calibrate(lambda: pin.aba(pm, pd, pq, pqd, ptau)), repeat),
        }
        batch["pinocchio, Python loop"] = {
            "rnea": best_time(lambda: [pin.rnea(pm, pd, P[k], PD[k], PDD[k]) for k in range(n_states)], 1, 3) / n_states,
            "crba": best_time(lambda: [pin.crba(pm, pd, P[k]) for k in range(n_states)], 1, 3) / n_states,
            "aba": best_time(lambda: [pin.aba(pm, pd, P[k], PD[k], PT[k]) for k in range(n_states)], 1, 3) / n_states,
        }

    print(f"rigidtree {rigidtree.__version__} vs pinocchio {pin.__version__ if pin else '(not installed)'}; "
          f"python {platform.python_version()}, numpy {np.__version__}, {os.cpu_count()} CPUs; "
          f"hoap3-right (23 DoF, rooted at R_FOOT); batch N = {n_states}; best of {repeat}; "
          f"batch backend {rigidtree._rigidtree._batch_backend()}")
    print()
    print("Single-state call (time per call, lower is better)")
    print(f"{'':12s} {'rnea':>12s} {'crba':>12s} {'aba':>12s}")
    for label, t in single.items():
        print(f"{label:12s} {fmt_us(t['rnea']):>12s} {fmt_us(t['crba']):>12s} {fmt_us(t['aba']):>12s}")
    print()
    print(f"Batch of {n_states} states (per state, and states per second)")
    print(f"{'':50s} {'rnea':>24s} {'crba':>24s} {'aba':>24s}")
    for label, t in batch.items():
        cells = [f"{fmt_us(t[a])} {fmt_rate(t[a])}" for a in ("rnea", "crba", "aba")]
        print(f"{label:50s} " + " ".join(f"{c:>24s}" for c in cells))
    if pin is not None:
        pl = batch["pinocchio, Python loop"]
        rb = batch[RT + ", one batched call"]
        ps, rs = single["pinocchio"], single[RT]
        print("Single call, Pinocchio time / rigidtree time: "
              + ", ".join(f"{a} ×{ps[a] / rs[a]:.1f}" for a in ("rnea", "crba", "aba")))
        print()
        print("Speed-up of one batched rigidtree call over a Python loop of Pinocchio calls: "
              + ", ".join(f"{a} ×{pl[a] / rb[a]:.1f}" for a in ("rnea", "crba", "aba")))


if __name__ == "__main__":
    main()
