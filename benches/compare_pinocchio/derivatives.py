#!/usr/bin/env python3
"""rigidtree vs Pinocchio's C++: the derivatives of the dynamics (issue 19).

Rows `rnea-derivatives` (computeRNEADerivatives: ∂τ/∂q, ∂τ/∂q̇, M) and `aba-derivatives`
(computeABADerivatives: ∂q̈/∂q, ∂q̈/∂q̇, M⁻¹) on the same URDFs and states as run.py (its venv,
build flags, model export and state files), interleaved round by round, the results of the
first states cross-checked (relative, joints mapped by name) before the table is printed; plus
central finite differences of ∂τ/∂q, ∂τ/∂q̇ through rigidtree's own RNEA (4·n RNEA calls) and how
many times faster the analytical form is.

Targets (issue 19): per call at most 0.5× Pinocchio's time; one-thread batch at least 3×
Pinocchio's per-call rate.

usage: python3 benches/compare_pinocchio/derivatives.py [--urdf A.urdf ...] [--rounds 5] [--quick]
"""
import argparse
import hashlib
import json
import os
import statistics
import struct
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import run as common  # noqa: E402  (run.py: venv, cargo build, URDF joint order, state files)

HERE, ROOT, WORK = common.HERE, common.ROOT, common.WORK / "derivatives"
ALGORITHMS = ["rnea-derivatives", "aba-derivatives"]
BLOCKS = ["dtau_dq", "dtau_dqd", "M", "dqdd_dq", "dqdd_dqd", "Minv"]
TARGET_PER_CALL = 0.5
TARGET_BATCH = 3.0


def build_pinocchio(args, prefix):
    """pinocchio_derivatives.cpp header-only at -O3 (-march=native unless --no-native), with
    the flags of run.py's build (see there why Eigen's alignment is pinned to 16 bytes)."""
    out = WORK / "build"
    out.mkdir(parents=True, exist_ok=True)
    exe = out / "pinocchio_derivatives"
    arch = [] if args.no_native else ["-march=native"]
    flags = ["-std=c++17", "-O3", "-DNDEBUG", "-fopenmp"] + arch + [
        "-DEIGEN_MAX_ALIGN_BYTES=16", "-DEIGEN_MAX_STATIC_ALIGN_BYTES=16",
        "-DEIGEN_MALLOC_ALREADY_ALIGNED=1",
        "-DBOOST_MPL_LIMIT_LIST_SIZE=30", "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
        "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", "-DBOOST_FUSION_INVOKE_MAX_ARITY=12",
        "-DPINOCCHIO_WITH_URDFDOM", "-DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3",
        "-DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0", "-DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0",
    ] + [f"-I{prefix / 'include' / d}" for d in ["", "eigen3", "urdfdom_headers", "urdfdom"]]
    sources = [HERE / "pinocchio_derivatives.cpp", HERE / "pinocchio_load.cpp"]
    key = hashlib.sha256()
    for s in sources:
        key.update(s.read_bytes())
    key.update(" ".join(flags).encode() + str(prefix).encode())
    stamp = exe.with_suffix(".stamp")
    if exe.exists() and stamp.exists() and stamp.read_text() == key.hexdigest():
        return exe
    lib = prefix / "lib"
    log_path = out / "gcc.log"
    common.log(f"compiling pinocchio_derivatives (minutes; output in {log_path}) ...")
    with open(log_path, "w") as f:
        for cmd in [
            ["g++"] + flags + ["-DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION", "-c", sources[1], "-o", out / "load.o"],
            ["g++"] + flags + ["-c", sources[0], "-o", out / "derivatives.o"],
            ["g++", "-fopenmp", out / "derivatives.o", out / "load.o", "-o", exe, f"-L{lib}",
             f"-Wl,-rpath,{lib}", "-lpinocchio_parsers", "-lpinocchio_default", "-lurdfdom_model"],
        ]:
            f.write("+ " + " ".join(str(c) for c in cmd) + "\n")
            f.flush()
            if subprocess.run([str(c) for c in cmd], stdout=f, stderr=subprocess.STDOUT).returncode:
                sys.exit(f"compiling pinocchio_derivatives failed: see {log_path}")
    stamp.write_text(key.hexdigest())
    return exe


def read_outputs(path):
    with open(path, "rb") as f:
        header = f.readline().split()
        assert header[0] == b"rtderiv", path
        k, dof = int(header[2]), int(header[3])
        out = {}
        for name in BLOCKS:
            data = struct.unpack(f"<{k * dof * dof}d", f.read(8 * k * dof * dof))
            out[name] = [data[i * dof * dof:(i + 1) * dof * dof] for i in range(k)]
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--urdf", action="append", default=[],
                   help="a fixed-base URDF (repeatable; default: the built-ins hoap3-right and "
                        "hoap3-upper exported by `rigidtree export-urdf`, and models/hoap3.urdf)")
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--states", type=int, default=2000, help="states per model = batch size")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--tolerance", type=float, default=1e-10)
    p.add_argument("--quick", action="store_true")
    p.add_argument("--no-native", action="store_true")
    args = p.parse_args()
    args.spatial = None
    args.pinocchio_prebuilt = False

    WORK.mkdir(parents=True, exist_ok=True)
    prefix = common.venv_prefix(args)
    pin_exe = build_pinocchio(args, prefix)
    rt_exe = common.build_cargo(args, "rigidtree_timer").parent / "derivatives_timer"

    urdfs = [Path(u).resolve() for u in args.urdf]
    if not urdfs:
        common.run(["cargo", "build", "--release", "--quiet", "-p", "rigidtree-cli"], cwd=ROOT)
        cli = ROOT / "target" / "release" / "rigidtree"
        gen = WORK / "urdf"
        gen.mkdir(exist_ok=True)
        for model in common.BUILTINS:
            out = gen / f"{model}.urdf"
            common.run([cli, "export-urdf", "--model", model, "-o", out])
            urdfs.append(out)
        urdfs.append(ROOT / "models" / "hoap3.urdf")
    timing = (["--rounds", "3", "--calls", "1000", "--warmup-ms", "20", "--batch-rounds", "1"]
              if args.quick else
              ["--rounds", "7", "--calls", "5000", "--warmup-ms", "200", "--batch-rounds", "5"])
    runs = WORK / "runs"
    runs.mkdir(exist_ok=True)
    load_before = " ".join(Path("/proc/loadavg").read_text().split()[:3])
    models = []
    for u in urdfs:
        names = common.joint_names(u)
        tag = u.stem
        states = runs / f"{tag}.states"
        common.write_states(states, names, args.states, args.seed)
        models.append({"tag": tag, "urdf": u, "names": names, "states": states})
    engines = [("pinocchio", pin_exe), ("rigidtree", rt_exe)]
    results = {m["tag"]: {e: [] for e, _ in engines} for m in models}
    for r in range(args.rounds):
        for m in models:
            for engine, exe in engines:
                stem = runs / f"{m['tag']}.{engine}.{r}"
                cmd = [exe, "--urdf", m["urdf"], "--states", m["states"], "--json", f"{stem}.json",
                       "--out", f"{stem}.out", "--single-states", "256", "--check", "16"] + timing
                common.log(f"round {r + 1}/{args.rounds}: {engine} on {m['tag']}")
                subprocess.run([str(c) for c in cmd], check=True)
                results[m["tag"]][engine].append(json.loads(Path(f"{stem}.json").read_text()))

    # The result check (round 0 outputs) comes before any number is printed.
    checks, ok = [], True
    for m in models:
        a = read_outputs(runs / f"{m['tag']}.rigidtree.0.out")
        b = read_outputs(runs / f"{m['tag']}.pinocchio.0.out")
        for name in BLOCKS:
            err = common.max_relative_error(a[name], b[name])
            good = err is not None and err <= args.tolerance
            ok &= good
            checks.append((m["tag"], name, err, good))
    if not ok:
        for c in checks:
            common.log(f"{c[0]} {c[1]}: {c[2]} {'ok' if c[3] else 'FAIL'}")
        sys.exit("result check FAILED: no timings reported")

    def med(tag, engine, algo, key):
        vals = [rep["algorithms"][algo].get(key) for rep in results[tag][engine] if algo in rep["algorithms"]]
        vals = [v for v in vals if v is not None]
        return statistics.median(vals) if vals else None

    def cpu_batch(tag, algo):
        vals = [statistics.median(rep["algorithms"][algo]["rounds_batch_twin"])
                for rep in results[tag]["rigidtree"] if rep["algorithms"][algo].get("rounds_batch_twin")]
        return statistics.median(vals) if vals else None

    def fmt(x, d=0):
        return "—" if x is None else f"{x:,.{d}f}"

    lines = ["| model | DoF | algorithm | rigidtree CPU ns | Pinocchio CPU ns | ratio (≤ 0.5) | "
             "rigidtree 1-thread batch CPU ns/sample | × Pinocchio's per-call rate (≥ 3) | "
             "Pinocchio 1-thread batch | rigidtree all threads | met |",
             "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|:---:|"]
    summary = []
    for m in models:
        dof = len(m["names"])
        for a in ALGORITHMS:
            rt, pn = med(m["tag"], "rigidtree", a, "ns_per_call_cpu"), med(m["tag"], "pinocchio", a, "ns_per_call_cpu")
            b1, pb1 = med(m["tag"], "rigidtree", a, "ns_per_sample_batch_1thread"), med(m["tag"], "pinocchio", a, "ns_per_sample_batch_1thread")
            # The one-thread batch's process CPU time per sample (the timer's rounds_batch_twin).
            b1c = cpu_batch(m["tag"], a)
            bn = med(m["tag"], "rigidtree", a, "ns_per_sample_batch")
            ratio = rt / pn if rt and pn else None
            speed = pn / b1c if pn and b1c else None
            met = ratio is not None and speed is not None and ratio <= TARGET_PER_CALL and speed >= TARGET_BATCH
            lines.append(f"| {m['tag']} | {dof} | {a} | {fmt(rt)} | {fmt(pn)} | {fmt(ratio, 2)} | {fmt(b1c)} ({fmt(b1)} wall) | "
                         f"{fmt(speed, 2)}× | {fmt(pb1)} | {fmt(bn)} | {'yes' if met else 'no'} |")
            summary.append({"model": m["tag"], "dof": dof, "algorithm": a, "rigidtree_cpu_ns": rt,
                            "pinocchio_cpu_ns": pn, "ratio": ratio, "rigidtree_batch_1thread_ns": b1,
                            "rigidtree_batch_1thread_cpu_ns": b1c,
                            "pinocchio_batch_1thread_ns": pb1, "rigidtree_batch_ns": bn,
                            "batch_speed_vs_pinocchio_call": speed})
    lines += ["", "Central finite differences of ∂τ/∂q, ∂τ/∂q̇ through rigidtree's RNEA (4·n calls, step 1e-6):", "",
              "| model | DoF | differences CPU ns | rnea-derivatives CPU ns | analytical × faster |",
              "|---|---:|---:|---:|---:|"]
    for m in models:
        fd = med(m["tag"], "rigidtree", "rnea-finite-differences", "ns_per_call_cpu")
        an = med(m["tag"], "rigidtree", "rnea-derivatives", "ns_per_call_cpu")
        lines.append(f"| {m['tag']} | {len(m['names'])} | {fmt(fd)} | {fmt(an)} | {fmt(fd / an if fd and an else None, 1)}× |")
    lines += ["", "Parts of rigidtree's aba-derivatives (CPU ns per call): ABA, CRBA + LᵀDL (for scale), the RNEA derivatives:", ""]
    for m in models:
        parts = [med(m["tag"], "rigidtree", x, "ns_per_call_cpu") for x in ("part-aba", "part-crba-ltdl", "rnea-derivatives", "aba-derivatives")]
        lines.append(f"- {m['tag']}: ABA {fmt(parts[0])}, CRBA + LᵀDL {fmt(parts[1])}, rnea-derivatives {fmt(parts[2])}, "
                     f"aba-derivatives {fmt(parts[3])}")
    lines += ["", "Result check (first 16 states, max ‖a − b‖∞ / ‖b‖∞, rigidtree vs Pinocchio):", ""]
    for tag, name, err, good in checks:
        lines.append(f"- {tag} {name}: {err:.2e} {'ok' if good else 'FAIL'}")
    rep0 = results[models[0]["tag"]]["pinocchio"][0]
    lines += ["", f"Pinocchio {rep0['version']} ({rep0['build']}); {args.rounds} interleaved rounds; CPU ns = "
              f"thread CPU time per call, median of the per-run medians; batch = {args.states} states. "
              f"Load average before the runs: {load_before} on {os.cpu_count()} cores."]
    text = "\n".join(lines)
    print(text)
    (WORK / "results.md").write_text(text + "\n")
    (WORK / "results.json").write_text(json.dumps({"per_call": summary, "checks": checks}, indent=1))
    common.log(f"wrote {WORK / 'results.md'}")


if __name__ == "__main__":
    main()
