#!/usr/bin/env python3
"""rigidtree vs Pinocchio (and optionally dynibo): same URDFs, same states, same timing loops.

What it does (everything lands under target/compare_pinocchio/, nothing is installed globally):
  1. a venv with pin (Pinocchio 4.x wheel, C++ headers and libraries under cmeel.prefix/),
     cmeel-eigen and cmeel-urdfdom-headers;
  2. compiles pinocchio_bench.cpp against that prefix (g++ -O3 -march=native, rpath), and builds
     rigidtree_timer (and dynibo_timer with --dynibo) with cargo -C target-cpu=native;
  3. writes the models' URDFs (the built-ins hoap3-right and hoap3-upper exported by `rigidtree
     export-urdf`, models/hoap3.urdf, or the --urdf files; plus synthetic trees from gen_urdf.py)
     and one seeded state file per model, read by every engine;
  4. runs the engines interleaved (pinocchio, rigidtree[, dynibo], ... for --rounds rounds),
     checks that the results agree to --tolerance (relative, joints mapped by name), and prints
     the table: model, algorithm, rigidtree ns, Pinocchio ns, ratio.

usage: python3 benches/compare_pinocchio/run.py [--urdf A.urdf --urdf B.urdf] [--no-synthetic]
                                                [--dynibo] [--rounds 5] [--quick]
"""
import argparse
import hashlib
import json
import os
import random
import shutil
import statistics
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
WORK = ROOT / "target" / "compare_pinocchio"
PIP_PACKAGES = ["pin==4.1.0", "cmeel-eigen", "cmeel-urdfdom-headers==3.0.0"]
ALGORITHMS = ["rnea", "crba", "fd_crba", "aba"]
load_before = None
# Targets of issue 7: rigidtree time / Pinocchio time at most this.
TARGETS = {"rnea": 1 / 3, "crba": 1 / 2, "fd_crba": 1 / 2, "aba": 1 / 2}
SYNTHETIC = ["twoarm8", "humanoid23", "humanoid34"]
BUILTINS = ["hoap3-right", "hoap3-upper"]


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def run(cmd, **kw):
    log("+ " + " ".join(str(c) for c in cmd))
    subprocess.run([str(c) for c in cmd], check=True, **kw)


# ---------------------------------------------------------------------------------------------
# Build


def venv_prefix(args):
    venv = WORK / "venv"
    py = venv / "bin" / "python"
    stamp = venv / "packages.txt"
    want = "\n".join(PIP_PACKAGES)
    if not py.exists():
        run([sys.executable, "-m", "venv", venv])
    if not stamp.exists() or stamp.read_text() != want:
        run([py, "-m", "pip", "install", "-q", "--disable-pip-version-check"] + PIP_PACKAGES)
        stamp.write_text(want)
    site = subprocess.run(
        [py, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        check=True, capture_output=True, text=True).stdout.strip()
    prefix = Path(site) / "cmeel.prefix"
    if not (prefix / "include" / "pinocchio").is_dir():
        sys.exit(f"no Pinocchio headers under {prefix}")
    return prefix


def build_pinocchio(args, prefix):
    out = WORK / "build"
    out.mkdir(parents=True, exist_ok=True)
    exe = out / ("pinocchio_bench_prebuilt" if args.pinocchio_prebuilt else "pinocchio_bench")
    arch = [] if args.no_native else ["-march=native"]
    common = ["-std=c++17", "-O3", "-DNDEBUG", "-fopenmp"] + arch + [
        # Keep Eigen's memory layout and allocator those of the wheel's libraries (built for
        # generic x86-64, 16-byte alignment): -march=native would otherwise make Eigen align to
        # 32/64 bytes and objects crossing into libpinocchio_parsers would be corrupted.
        "-DEIGEN_MAX_ALIGN_BYTES=16", "-DEIGEN_MAX_STATIC_ALIGN_BYTES=16",
        "-DEIGEN_MALLOC_ALREADY_ALIGNED=1",
        # The compile definitions of the pinocchio CMake targets.
        "-DBOOST_MPL_LIMIT_LIST_SIZE=30", "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
        "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", "-DBOOST_FUSION_INVOKE_MAX_ARITY=12",
        "-DPINOCCHIO_WITH_URDFDOM", "-DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3",
        "-DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0",
        "-DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0",
    ] + [f"-I{prefix / 'include' / d}" for d in ["", "eigen3", "urdfdom_headers", "urdfdom"]]
    # By default the timed algorithms are compiled here from Pinocchio's headers (the fastest
    # Pinocchio one can have on this machine); --pinocchio-prebuilt uses the wheel's
    # precompiled double instantiations instead.
    bench_defs = ["-DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION"] if args.pinocchio_prebuilt else []
    sources = [HERE / "pinocchio_bench.cpp", HERE / "pinocchio_load.cpp"]
    key = hashlib.sha256()
    for s in sources:
        key.update(s.read_bytes())
    key.update(" ".join(common + bench_defs).encode())
    key.update(str(prefix).encode())
    stamp = exe.with_suffix(".stamp")
    if exe.exists() and stamp.exists() and stamp.read_text() == key.hexdigest():
        return exe
    lib = prefix / "lib"
    tag = exe.name
    gcc_log = out / f"{tag}.gcc.log"
    log(f"compiling {tag} (a few minutes; compiler output in {gcc_log}) ...")
    with open(gcc_log, "w") as f:
        for cmd in [
            ["g++"] + common + ["-DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION", "-c", sources[1],
                                "-o", out / f"{tag}_load.o"],
            ["g++"] + common + bench_defs + ["-c", sources[0], "-o", out / f"{tag}.o"],
            ["g++", "-fopenmp", out / f"{tag}.o", out / f"{tag}_load.o", "-o", exe, f"-L{lib}",
             f"-Wl,-rpath,{lib}", "-lpinocchio_parsers", "-lpinocchio_default", "-lurdfdom_model"],
        ]:
            f.write("+ " + " ".join(str(c) for c in cmd) + "\n")
            f.flush()
            if subprocess.run([str(c) for c in cmd], stdout=f, stderr=subprocess.STDOUT).returncode:
                sys.exit(f"compiling pinocchio_bench failed: see {gcc_log}")
    stamp.write_text(key.hexdigest())
    return exe


def build_cargo(args, name):
    env = dict(os.environ)
    env["CARGO_TARGET_DIR"] = str(WORK / "cargo")
    if not args.no_native:
        env["RUSTFLAGS"] = (env.get("RUSTFLAGS", "") + " -C target-cpu=native").strip()
    project = HERE / name
    if name == "rigidtree_timer" and args.spatial:
        # A copy of the timer whose path dependency is the given crates/spatial (e.g. of an
        # exported commit), so that a committed version can be timed while the tree changes.
        spatial = Path(args.spatial).resolve()
        if not (spatial / "Cargo.toml").exists():
            sys.exit(f"--spatial {spatial}: no Cargo.toml")
        alt = WORK / "alt"
        if alt.exists():
            shutil.rmtree(alt)
        shutil.copytree(project, alt / name, ignore=shutil.ignore_patterns("target", "Cargo.lock"))
        shutil.copy(HERE / "timer_common.rs", alt / "timer_common.rs")
        manifest = (alt / name / "Cargo.toml").read_text()
        manifest = manifest.replace('path = "../../../crates/spatial"', f'path = "{spatial}"')
        manifest = manifest.replace('name = "rigidtree_timer"', 'name = "rigidtree_timer_alt"')
        (alt / name / "Cargo.toml").write_text(manifest)
        project, name = alt / name, "rigidtree_timer_alt"
    run(["cargo", "build", "--release", "--quiet", "--manifest-path", project / "Cargo.toml"], env=env)
    return WORK / "cargo" / "release" / name


# ---------------------------------------------------------------------------------------------
# Models and states


def joint_names(urdf):
    """Moving joints in depth-first order from the root, children in document order."""
    robot = ET.parse(urdf).getroot()
    joints = robot.findall("joint")
    children, child_links = {}, set()
    for j in joints:
        children.setdefault(j.find("parent").get("link"), []).append(j)
        child_links.add(j.find("child").get("link"))
    roots = [l.get("name") for l in robot.findall("link") if l.get("name") not in child_links]
    if len(roots) != 1:
        sys.exit(f"{urdf}: expected one root link, found {roots}")
    names = []

    def visit(link):
        for j in children.get(link, []):
            if j.get("type") != "fixed":
                if j.get("type") in ("floating", "planar", "continuous"):
                    sys.exit(f"{urdf}: joint {j.get('name')} is {j.get('type')}; "
                             "the comparison takes revolute and prismatic joints only")
                names.append(j.get("name"))
            visit(j.find("child").get("link"))

    visit(roots[0])
    return names


def write_states(path, names, count, seed):
    """q, q̇, q̈, τ uniform in [−1, 1) (the range of spatial::random::random_state)."""
    rng = random.Random(seed)
    dof = len(names)
    with open(path, "wb") as f:
        f.write(f"rtstates 1 {count} {dof} {' '.join(names)}\n".encode())
        for _ in range(4):
            f.write(struct.pack(f"<{count * dof}d",
                                *(rng.uniform(-1.0, 1.0) for _ in range(count * dof))))


def read_outputs(path):
    with open(path, "rb") as f:
        header = f.readline().split()
        k, dof = int(header[2]), int(header[3])
        blocks = {}
        for name, width in [("rnea", dof), ("crba", dof * dof), ("fd_crba", dof), ("aba", dof)]:
            data = struct.unpack(f"<{k * width}d", f.read(8 * k * width))
            blocks[name] = [data[i * width:(i + 1) * width] for i in range(k)]
    return blocks


def max_relative_error(a, b):
    """max over states of ‖a − b‖∞ / ‖b‖∞ (None when a has no such output)."""
    worst = 0.0
    for x, y in zip(a, b):
        if any(v != v for v in x):
            return None
        scale = max(max(abs(v) for v in y), 1e-300)
        worst = max(worst, max(abs(u - v) for u, v in zip(x, y)) / scale)
    return worst


# ---------------------------------------------------------------------------------------------


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--urdf", action="append", default=[],
                   help="a fixed-base URDF to compare (repeatable; default: the built-ins "
                        "hoap3-right and hoap3-upper exported by `rigidtree export-urdf`, and "
                        "models/hoap3.urdf)")
    p.add_argument("--no-synthetic", action="store_true",
                   help="skip the generated twoarm8 / humanoid23 / humanoid34 URDFs")
    p.add_argument("--dynibo", action="store_true", help="add a dynibo row (dynibo_timer)")
    p.add_argument("--rounds", type=int, default=5, help="interleaved rounds (default 5)")
    p.add_argument("--states", type=int, default=10000, help="states per model = batch size")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--tolerance", type=float, default=1e-10)
    p.add_argument("--quick", action="store_true", help="short timing loops (smoke test)")
    p.add_argument("--no-native", action="store_true",
                   help="build both sides for generic x86-64 instead of -march=native")
    p.add_argument("--spatial", metavar="DIR",
                   help="time this crates/spatial instead of the work tree's (e.g. one exported "
                        "with `git archive COMMIT | tar -x -C DIR`, then DIR/crates/spatial)")
    p.add_argument("--pinocchio-prebuilt", action="store_true",
                   help="time the wheel's precompiled Pinocchio instead of header-only -O3 -march=native")
    p.add_argument("--no-floating", action="store_true",
                   help="skip the floating-base section (free-flyer models/hoap3.urdf, contacts)")
    p.add_argument("--floating-only", action="store_true",
                   help="run only the floating-base section")
    args = p.parse_args()

    WORK.mkdir(parents=True, exist_ok=True)
    prefix = venv_prefix(args)
    if args.floating_only:
        floating_section(args, prefix, build_cargo(args, "rigidtree_timer"), None)
        return
    pin_exe = build_pinocchio(args, prefix)
    rt_exe = build_cargo(args, "rigidtree_timer")
    dy_exe = build_cargo(args, "dynibo_timer") if args.dynibo else None

    urdfs = [Path(u).resolve() for u in args.urdf]
    if not args.urdf:
        # The models: the built-in re-rooted / locked HOAP-3 models, exported as URDF
        # by the CLI (so that Pinocchio loads exactly the same tree), and the whole robot.
        run(["cargo", "build", "--release", "--quiet", "-p", "rigidtree-cli"], cwd=ROOT)
        cli = ROOT / "target" / "release" / "rigidtree"
        gen = WORK / "urdf"
        gen.mkdir(exist_ok=True)
        for model in BUILTINS:
            out = gen / f"{model}.urdf"
            run([cli, "export-urdf", "--model", model, "-o", out])
            urdfs.append(out)
        urdfs.append(ROOT / "models" / "hoap3.urdf")
    if not args.no_synthetic:
        gen = WORK / "urdf"
        gen.mkdir(exist_ok=True)
        for shape in SYNTHETIC:
            out = gen / f"{shape}.urdf"
            run([sys.executable, HERE / "gen_urdf.py", "--shape", shape, "-o", out])
            urdfs.append(out)

    timing = (["--rounds", "3", "--calls", "2000", "--warmup-ms", "20", "--batch-rounds", "1"]
              if args.quick else
              ["--rounds", "7", "--calls", "20000", "--warmup-ms", "200", "--batch-rounds", "9"])
    engines = [("pinocchio", pin_exe), ("rigidtree", rt_exe)] + ([("dynibo", dy_exe)] if dy_exe else [])
    runs = WORK / "runs"
    if runs.exists():
        shutil.rmtree(runs)
    runs.mkdir()

    global load_before
    load_before = " ".join(Path("/proc/loadavg").read_text().split()[:3]) if Path("/proc/loadavg").exists() else "?"
    models = []
    for u in urdfs:
        names = joint_names(u)
        tag = u.stem
        while any(m["tag"] == tag for m in models):  # two files with the same name
            tag += "_"
        states = runs / f"{tag}.states"
        write_states(states, names, args.states, args.seed)
        models.append({"tag": tag, "urdf": u, "names": names, "states": states})

    # results[tag][engine] = list of JSON reports, one per round
    results = {m["tag"]: {e: [] for e, _ in engines} for m in models}
    for r in range(args.rounds):
        for m in models:
            for engine, exe in engines:
                stem = runs / f"{m['tag']}.{engine}.{r}"
                cmd = [exe, "--urdf", m["urdf"], "--states", m["states"], "--json",
                       f"{stem}.json", "--out", f"{stem}.out", "--single-states", "256"] + timing
                log(f"round {r + 1}/{args.rounds}: {engine} on {m['tag']}")
                subprocess.run([str(c) for c in cmd], check=True)
                results[m["tag"]][engine].append(json.loads(Path(f"{stem}.json").read_text()))

    # Result check (round 0 outputs): rigidtree against Pinocchio; dynibo against rigidtree run
    # with dynibo's gravity.
    checks, ok = [], True
    for m in models:
        pin_out = read_outputs(runs / f"{m['tag']}.pinocchio.0.out")
        rt_out = read_outputs(runs / f"{m['tag']}.rigidtree.0.out")
        for a in ALGORITHMS:
            err = max_relative_error(rt_out[a], pin_out[a])
            good = err is not None and err <= args.tolerance
            ok &= good
            checks.append((m["tag"], "rigidtree vs pinocchio", a, err, good))
        if dy_exe:
            ref = runs / f"{m['tag']}.rigidtree.g980665.out"
            subprocess.run([str(c) for c in [rt_exe, "--urdf", m["urdf"], "--states", m["states"],
                                             "--out", ref, "--gravity", "9.80665"]], check=True)
            ref_out = read_outputs(ref)
            dy_out = read_outputs(runs / f"{m['tag']}.dynibo.0.out")
            for a in ALGORITHMS:
                err = max_relative_error(dy_out[a], ref_out[a])
                good = err is None or err <= 1e-9
                checks.append((m["tag"], "dynibo vs rigidtree (g=9.80665)", a, err, good))

    # Tables
    def med(tag, engine, algo, key):
        vals = [rep["algorithms"][algo].get(key) for rep in results[tag][engine]]
        vals = [v for v in vals if v is not None]
        return statistics.median(vals) if vals else None

    def best(tag, engine, algo):
        """The fastest round of all runs: robust when other processes share the cores."""
        vals = [x for rep in results[tag][engine] for x in rep["algorithms"][algo].get("rounds_ns_per_call") or []]
        return min(vals) if vals else None

    def paired_scaling(tag, engine, algo):
        """Median over all rounds of (1-thread time / all-threads time) of the same round (the
        rigidtree timer interleaves them), the best-case ratio of the fastest rounds, and the
        machine's own scaling: the median of (1-thread time / time per sample of two
        independent 1-thread batches run at once) of the same round."""
        ratios, machine, ones, alls = [], [], [], []
        for rep in results[tag][engine]:
            r1 = rep["algorithms"][algo].get("rounds_batch_1thread") or []
            rn = rep["algorithms"][algo].get("rounds_batch") or []
            rt = rep["algorithms"][algo].get("rounds_batch_twin") or []
            ratios += [a / b for a, b in zip(r1, rn)]
            machine += [a / b for a, b in zip(r1, rt)]
            ones += r1
            alls += rn
        if not ratios:
            return None, None, None
        return (statistics.median(ratios), min(ones) / min(alls),
                statistics.median(machine) if machine else None)

    def fmt(x, digits=0):
        return "—" if x is None else f"{x:,.{digits}f}"

    summary = []
    lines = []
    head = ("| model | DoF | algorithm | rigidtree ns | Pinocchio ns | ratio "
            "| rigidtree CPU ns | Pinocchio CPU ns | CPU ratio | target | met |")
    sep = "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|:---:|"
    if dy_exe:
        head += " dynibo CPU ns | dynibo/Pinocchio (CPU) |"
        sep += "---:|---:|"
    lines += [head, sep]
    for m in models:
        dof = len(m["names"])
        for a in ALGORITHMS:
            rt, pn = med(m["tag"], "rigidtree", a, "ns_per_call"), med(m["tag"], "pinocchio", a, "ns_per_call")
            rtc, pnc = med(m["tag"], "rigidtree", a, "ns_per_call_cpu"), med(m["tag"], "pinocchio", a, "ns_per_call_cpu")
            ratio = rt / pn if rt and pn else None
            ratio_c = rtc / pnc if rtc and pnc else None
            verdict = ratio_c if ratio_c is not None else ratio
            row = (f"| {m['tag']} | {dof} | {a} | {fmt(rt)} | {fmt(pn)} | {fmt(ratio, 2)} | "
                   f"{fmt(rtc)} | {fmt(pnc)} | {fmt(ratio_c, 2)} | ≤ {TARGETS[a]:.2f} | "
                   f"{'yes' if verdict is not None and verdict <= TARGETS[a] else 'no'} |")
            entry = {"model": m["tag"], "dof": dof, "algorithm": a, "rigidtree_ns": rt,
                     "pinocchio_ns": pn, "ratio": ratio, "rigidtree_cpu_ns": rtc,
                     "pinocchio_cpu_ns": pnc, "cpu_ratio": ratio_c, "target": TARGETS[a],
                     "rigidtree_min_ns": best(m["tag"], "rigidtree", a),
                     "pinocchio_min_ns": best(m["tag"], "pinocchio", a)}
            if dy_exe:
                dyc = med(m["tag"], "dynibo", a, "ns_per_call_cpu")
                row += f" {fmt(dyc)} | {fmt(dyc / pnc if dyc and pnc else None, 2)} |"
                entry["dynibo_cpu_ns"] = dyc
                entry["dynibo_ns"] = med(m["tag"], "dynibo", a, "ns_per_call")
            lines.append(row)
            summary.append(entry)
    lines += ["", "Batch, ns per sample over the state file "
              f"({args.states} samples; rigidtree: spatial::batch in a rayon pool; "
              "Pinocchio: a loop of single calls, OpenMP for all threads):", "",
              "| model | algorithm | rigidtree 1 thread | Pinocchio 1 thread | ratio | "
              "rigidtree all threads | Pinocchio all threads | ratio | "
              "rigidtree 1 thread vs Pinocchio's rate (≥ 4×) | rigidtree scaling (≥ 1.8×) | "
              "scaling, fastest rounds | machine's scaling (two 1-thread batches at once) | met |",
              "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|:---:|"]
    for m in models:
        for a in ALGORITHMS:
            r1 = med(m["tag"], "rigidtree", a, "ns_per_sample_batch_1thread")
            p1 = med(m["tag"], "pinocchio", a, "ns_per_sample_batch_1thread")
            rn = med(m["tag"], "rigidtree", a, "ns_per_sample_batch")
            pn = med(m["tag"], "pinocchio", a, "ns_per_sample_batch")
            # The batch targets: one core at least 4x Pinocchio's single-thread rate
            # (its per-call CPU time, the table above), and >= 1.8x from 1 to all threads.
            pc = med(m["tag"], "pinocchio", a, "ns_per_call_cpu")
            speed = pc / r1 if pc and r1 else None
            scaling, scaling_best, machine = paired_scaling(m["tag"], "rigidtree", a)
            met = speed is not None and scaling is not None and speed >= 4 and scaling >= 1.8
            lines.append(f"| {m['tag']} | {a} | {fmt(r1)} | {fmt(p1)} | "
                         f"{fmt(r1 / p1 if r1 and p1 else None, 2)} | {fmt(rn)} | {fmt(pn)} | "
                         f"{fmt(rn / pn if rn and pn else None, 2)} | "
                         f"{fmt(speed, 2)}× | {fmt(scaling, 2)}× | {fmt(scaling_best, 2)}× | "
                         f"{fmt(machine, 2)}× | {'yes' if met else 'no'} |")
    lines += ["", "Result check (max over the first states of ‖a − b‖∞ / ‖b‖∞):", ""]
    for tag, what, a, err, good in checks:
        e = "n/a (not provided)" if err is None else f"{err:.2e}"
        lines.append(f"- {tag} {a}: {what}: {e} {'ok' if good else 'FAIL'}")
    lines += ["", "Joint order (the state file is depth-first in URDF document order):"]
    for m in models:
        for engine, _ in engines:
            order = results[m["tag"]][engine][0]["joint_order"]
            same = "same as the file" if order == m["names"] else "differs (mapped by name)"
            lines.append(f"- {m['tag']} {engine}: {same}")
    rep0 = results[models[0]["tag"]]["pinocchio"][0]
    if args.spatial:
        lines += ["", f"rigidtree: crates/spatial from {Path(args.spatial).resolve()}"]
    load = f" Load average before the runs: {load_before} on {os.cpu_count()} cores." if load_before else ""
    lines += ["", f"Pinocchio {rep0['version']} ({rep0['build']}), {rep0['threads']} threads; "
              f"{args.rounds} interleaved rounds; ns = wall time, CPU ns = thread CPU time "
              f"(not inflated while other processes hold the core), each the median of the "
              f"per-run medians; 'met' compares the CPU ratio with the target.{load}"]
    text = "\n".join(lines)
    print(text)
    (WORK / "results.md").write_text(text + "\n")
    if not args.no_floating:
        floating_section(args, prefix, rt_exe, WORK / "results.md")
    (WORK / "results.json").write_text(json.dumps(
        {"per_call": summary, "checks": [c[:4] for c in checks], "raw": {
            t: {e: v for e, v in d.items()} for t, d in results.items()}}, indent=1, default=str))
    log(f"wrote {WORK / 'results.md'} and {WORK / 'results.json'}")
    if not ok:
        sys.exit("result check FAILED")


# ---------------------------------------------------------------------------------------------
# Floating base and contacts (issue 17): models/hoap3.urdf with a free-flyer at its root link,
# RNEA, ABA and constrained dynamics with 6D contacts at both soles.

FLOATING_URDF = ROOT / "models" / "hoap3.urdf"
FLOATING_CONTACTS = "R_FOOT,L_FOOT"
FLOATING_ALGORITHMS = ["rnea", "aba", "contact_dynamics"]
# rigidtree time / Pinocchio time at most this (issue 17); constraintDynamics for contact_dynamics.
FLOATING_TARGETS = {"rnea": 0.5, "aba": 0.5, "contact_dynamics": 0.5}
FLOATING_TOLERANCE = {"rnea": 1e-10, "aba": 1e-10, "contact_dynamics": 1e-9, "forces": 1e-9}


def build_pinocchio_floating(args, prefix):
    """pinocchio_floating.cpp (+ pinocchio_load_floating.cpp), flags as build_pinocchio's."""
    out = WORK / "build"
    out.mkdir(parents=True, exist_ok=True)
    exe = out / "pinocchio_floating"
    arch = [] if args.no_native else ["-march=native"]
    common = ["-std=c++17", "-O3", "-DNDEBUG"] + arch + [
        "-DEIGEN_MAX_ALIGN_BYTES=16", "-DEIGEN_MAX_STATIC_ALIGN_BYTES=16",
        "-DEIGEN_MALLOC_ALREADY_ALIGNED=1",
        "-DBOOST_MPL_LIMIT_LIST_SIZE=30", "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
        "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", "-DBOOST_FUSION_INVOKE_MAX_ARITY=12",
        "-DPINOCCHIO_WITH_URDFDOM", "-DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3",
        "-DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0",
        "-DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0",
    ] + [f"-I{prefix / 'include' / d}" for d in ["", "eigen3", "urdfdom_headers", "urdfdom"]]
    sources = [HERE / "pinocchio_floating.cpp", HERE / "pinocchio_load_floating.cpp"]
    key = hashlib.sha256()
    for src in sources:
        key.update(src.read_bytes())
    key.update(" ".join(common).encode())
    key.update(str(prefix).encode())
    stamp = exe.with_suffix(".stamp")
    if exe.exists() and stamp.exists() and stamp.read_text() == key.hexdigest():
        return exe
    lib = prefix / "lib"
    gcc_log = out / "pinocchio_floating.gcc.log"
    log(f"compiling pinocchio_floating (a few minutes; compiler output in {gcc_log}) ...")
    with open(gcc_log, "w") as f:
        for cmd in [
            ["g++"] + common + ["-DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION", "-c", sources[1],
                                "-o", out / "pinocchio_floating_load.o"],
            ["g++"] + common + ["-c", sources[0], "-o", out / "pinocchio_floating.o"],
            ["g++", out / "pinocchio_floating.o", out / "pinocchio_floating_load.o", "-o", exe,
             f"-L{lib}", f"-Wl,-rpath,{lib}", "-lpinocchio_parsers", "-lpinocchio_default",
             "-lurdfdom_model"],
        ]:
            f.write("+ " + " ".join(str(c) for c in cmd) + "\n")
            f.flush()
            if subprocess.run([str(c) for c in cmd], stdout=f, stderr=subprocess.STDOUT).returncode:
                sys.exit(f"compiling pinocchio_floating failed: see {gcc_log}")
    stamp.write_text(key.hexdigest())
    return exe


def write_floating_states(path, names, count, seed):
    """rigidtree's conventions: q = [x y z qx qy qz qw, joints] (position in [−1, 1) m, a
    uniformly random unit quaternion), v = [ω; v, joints] and τ = [n; f, joints] in [−1, 1)."""
    rng = random.Random(seed)
    nj = len(names)
    nq, nv = 7 + nj, 6 + nj
    q, v, tau = [], [], []
    for _ in range(count):
        quat = [rng.gauss(0.0, 1.0) for _ in range(4)]
        norm = sum(x * x for x in quat) ** 0.5
        q += [rng.uniform(-1.0, 1.0) for _ in range(3)] + [x / norm for x in quat]
        q += [rng.uniform(-1.0, 1.0) for _ in range(nj)]
    for block in (v, tau):
        block += [rng.uniform(-1.0, 1.0) for _ in range(count * nv)]
    with open(path, "wb") as f:
        f.write(f"rtfloat 1 {count} {nq} {nv} {' '.join(names)}\n".encode())
        for block in (q, v, tau):
            f.write(struct.pack(f"<{len(block)}d", *block))


def read_floating_outputs(path):
    with open(path, "rb") as f:
        header = f.readline().split()
        k, nv, m = int(header[2]), int(header[3]), int(header[4])
        blocks = {}
        for name, width in [("rnea", nv), ("aba", nv), ("contact_dynamics", nv), ("forces", m)]:
            data = struct.unpack(f"<{k * width}d", f.read(8 * k * width))
            blocks[name] = [data[i * width:(i + 1) * width] for i in range(k)]
    return blocks


def floating_section(args, prefix, rt_exe, results_md):
    """Pinocchio (JointModelFreeFlyer) and rigidtree (with_floating_base) on models/hoap3.urdf,
    interleaved; the outputs are checked before the timed rounds."""
    pin_exe = build_pinocchio_floating(args, prefix)
    rt_exe = rt_exe.parent / "rigidtree_floating"
    runs = WORK / "runs_floating"
    if runs.exists():
        shutil.rmtree(runs)
    runs.mkdir(parents=True)
    names = joint_names(FLOATING_URDF)
    states = runs / "hoap3_floating.states"
    write_floating_states(states, names, max(args.states // 10, 256), args.seed)
    load = " ".join(Path("/proc/loadavg").read_text().split()[:3]) if Path("/proc/loadavg").exists() else "?"
    engines = [("pinocchio", pin_exe), ("rigidtree", rt_exe)]

    def once(engine, exe, stem, timing):
        cmd = [exe, "--urdf", FLOATING_URDF, "--states", states, "--json", f"{stem}.json",
               "--out", f"{stem}.out", "--contacts", FLOATING_CONTACTS, "--single-states", "256"] + timing
        subprocess.run([str(c) for c in cmd], check=True)
        return json.loads(Path(f"{stem}.json").read_text())

    # Result check first (short timing loops), then the timed rounds.
    short = ["--rounds", "1", "--calls", "10", "--warmup-ms", "0"]
    for engine, exe in engines:
        log(f"floating base: {engine}, result check")
        once(engine, exe, runs / f"check.{engine}", short)
    pin_out = read_floating_outputs(runs / "check.pinocchio.out")
    rt_out = read_floating_outputs(runs / "check.rigidtree.out")
    checks, ok = [], True
    for a in FLOATING_ALGORITHMS + ["forces"]:
        err = max_relative_error(rt_out[a], pin_out[a])
        good = err is not None and err <= FLOATING_TOLERANCE[a]
        ok &= good
        checks.append((a, err, good))
    if not ok:
        for a, err, good in checks:
            log(f"floating base {a}: {err} {'ok' if good else 'FAIL'}")
        sys.exit("floating-base result check FAILED (nothing timed)")
    timing = (["--rounds", "3", "--calls", "2000", "--warmup-ms", "20"] if args.quick else
              ["--rounds", "7", "--calls", "20000", "--warmup-ms", "200"])
    results = {e: [] for e, _ in engines}
    for r in range(args.rounds):
        for engine, exe in engines:
            log(f"floating base, round {r + 1}/{args.rounds}: {engine}")
            results[engine].append(once(engine, exe, runs / f"{engine}.{r}", timing))

    def med(engine, algo, key):
        return statistics.median(rep["algorithms"][algo][key] for rep in results[engine])

    def fmt(x, digits=0):
        return "—" if x is None else f"{x:,.{digits}f}"

    nv = results["rigidtree"][0]["nv"]
    lines = ["", f"Floating base: {FLOATING_URDF.relative_to(ROOT)} with a free-flyer (nq = {nv + 1}, "
             f"nv = {nv}; Pinocchio: buildModel(urdf, JointModelFreeFlyer()); rigidtree: "
             f"Model::with_floating_base), 6D contacts at {FLOATING_CONTACTS.replace(',', ' and ')} "
             "(Pinocchio: initConstraintDynamics once, constraintDynamics with CONTACT_6D LOCAL "
             "RigidConstraintModels and ProximalSettings(1e-12, mu = 0, 1 iteration)):", "",
             "| model | nv | algorithm | rigidtree ns | Pinocchio ns | ratio | rigidtree CPU ns "
             "| Pinocchio CPU ns | CPU ratio | target | met |",
             "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|:---:|"]
    summary = []
    for a in FLOATING_ALGORITHMS:
        rt, pn = med("rigidtree", a, "ns_per_call"), med("pinocchio", a, "ns_per_call")
        rtc, pnc = med("rigidtree", a, "ns_per_call_cpu"), med("pinocchio", a, "ns_per_call_cpu")
        ratio, ratio_c = rt / pn, rtc / pnc
        label = "contact_dynamics (Pinocchio: constraintDynamics)" if a == "contact_dynamics" else a
        lines.append(f"| hoap3.urdf + free-flyer | {nv} | {label} | {fmt(rt)} | {fmt(pn)} | "
                     f"{fmt(ratio, 2)} | {fmt(rtc)} | {fmt(pnc)} | {fmt(ratio_c, 2)} | "
                     f"≤ {FLOATING_TARGETS[a]:.2f} | {'yes' if ratio_c <= FLOATING_TARGETS[a] else 'no'} |")
        summary.append({"algorithm": a, "nv": nv, "rigidtree_ns": rt, "pinocchio_ns": pn,
                        "ratio": ratio, "rigidtree_cpu_ns": rtc, "pinocchio_cpu_ns": pnc,
                        "cpu_ratio": ratio_c, "target": FLOATING_TARGETS[a]})
    lines += ["", "Result check before timing (max over the first states of ‖a − b‖∞ / ‖b‖∞; "
              "velocities, torques and wrenches permuted between [v; ω] and [ω; v]):", ""]
    for a, err, good in checks:
        lines.append(f"- floating {a}: rigidtree vs pinocchio: {err:.2e} "
                     f"(tolerance {FLOATING_TOLERANCE[a]:.0e}) {'ok' if good else 'FAIL'}")
    lines += ["", f"{args.rounds} interleaved rounds; load average before: {load} on "
              f"{os.cpu_count()} cores."]
    text = "\n".join(lines)
    print(text)
    md = results_md or (WORK / "results_floating.md")
    with open(md, "a" if results_md else "w") as f:
        f.write(text + "\n")
    (WORK / "results_floating.json").write_text(json.dumps(
        {"per_call": summary, "checks": checks, "raw": results}, indent=1, default=str))
    log(f"wrote {md} and {WORK / 'results_floating.json'}")


if __name__ == "__main__":
    main()
