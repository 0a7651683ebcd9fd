// Pinocchio side of the rigidtree / Pinocchio comparison (benches/compare_pinocchio/run.py).
//
// Loads a URDF with a fixed base, reads the shared state file written by run.py, times RNEA,
// CRBA, forward dynamics through CRBA + Cholesky, and ABA (median ns per call over rounds) and
// batch loops over all states (ns per sample, 1 thread and all OpenMP threads), then writes the
// timings as JSON and the outputs of the first states for the result check.
//
// State file: one ASCII header line "rtstates 1 N DOF name_0 ... name_{DOF-1}\n", then four
// row-major N x DOF blocks of little-endian f64: q, qd, qdd, tau; columns in header joint order.
// Output file: header line "rtout 1 K DOF pinocchio\n", then blocks in header joint order:
// tau = RNEA(q, qd, qdd) (K x DOF), H(q) (K x DOF x DOF), qdd = FD_crba(q, qd, tau) (K x DOF),
// qdd = ABA(q, qd, tau) (K x DOF).
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/cholesky.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pin = pinocchio;

// pinocchio_load.cpp
void load_urdf_fixed_base(const std::string& path, pinocchio::Model& model);
using Clock = std::chrono::steady_clock;

struct Options {
  std::string urdf, states, json, out;
  int rounds = 7;                // timing rounds (median taken)
  long calls = 20000;            // calls per round for single-call timing
  long single_states = 256;      // distinct states cycled through by single calls
  double warmup_ms = 200;        // warm-up before each algorithm
  int batch_rounds = 5;          // rounds of batch timing
  long check = 64;               // states whose outputs are dumped
};

static void usage() {
  std::fprintf(stderr,
               "usage: pinocchio_bench --urdf F --states F --json F --out F [--rounds R] "
               "[--calls C] [--single-states M] [--warmup-ms W] [--batch-rounds B] [--check K]\n");
  std::exit(2);
}

static Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (i + 1 >= argc) usage();
    std::string v = argv[++i];
    if (a == "--urdf") o.urdf = v;
    else if (a == "--states") o.states = v;
    else if (a == "--json") o.json = v;
    else if (a == "--out") o.out = v;
    else if (a == "--rounds") o.rounds = std::stoi(v);
    else if (a == "--calls") o.calls = std::stol(v);
    else if (a == "--single-states") o.single_states = std::stol(v);
    else if (a == "--warmup-ms") o.warmup_ms = std::stod(v);
    else if (a == "--batch-rounds") o.batch_rounds = std::stoi(v);
    else if (a == "--check") o.check = std::stol(v);
    else usage();
  }
  if (o.urdf.empty() || o.states.empty() || o.json.empty() || o.out.empty()) usage();
  return o;
}

struct States {
  long n = 0;
  int dof = 0;
  std::vector<std::string> names;
  std::vector<double> q, qd, qdd, tau;  // row-major n x dof, file joint order
};

static States read_states(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("cannot open " + path);
  std::string line;
  std::getline(f, line);
  std::istringstream h(line);
  std::string magic;
  int version;
  States s;
  h >> magic >> version >> s.n >> s.dof;
  if (magic != "rtstates" || version != 1) throw std::runtime_error(path + ": not a state file");
  s.names.resize(s.dof);
  for (auto& n : s.names) h >> n;
  for (auto* v : {&s.q, &s.qd, &s.qdd, &s.tau}) {
    v->resize(size_t(s.n) * s.dof);
    f.read(reinterpret_cast<char*>(v->data()), std::streamsize(v->size() * sizeof(double)));
  }
  if (!f) throw std::runtime_error(path + ": truncated");
  return s;
}

static double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

static volatile double g_sink;  // keeps results alive

// CPU time of this thread (ns): unlike wall time, not inflated while other processes hold the core.
static double thread_cpu_ns() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e9 + double(t.tv_nsec);
}

// ns per call of f(k) in each round of `calls` calls, k cycling through `states`: wall time,
// and thread CPU time into *cpu.
static std::vector<double> time_single(const Options& o, long states,
                                       const std::function<double(long)>& f,
                                       std::vector<double>* cpu) {
  double sink = 0;
  auto t_end = Clock::now() + std::chrono::microseconds(long(o.warmup_ms * 1000));
  long k = 0;
  while (Clock::now() < t_end)
    for (int i = 0; i < 100; ++i) { sink += f(k); k = (k + 1) % states; }
  std::vector<double> ns;
  for (int r = 0; r < o.rounds; ++r) {
    k = 0;
    double c0 = thread_cpu_ns();
    auto t0 = Clock::now();
    for (long i = 0; i < o.calls; ++i) {
      sink += f(k);
      if (++k == states) k = 0;
    }
    auto t1 = Clock::now();
    double c1 = thread_cpu_ns();
    ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / double(o.calls));
    cpu->push_back((c1 - c0) / double(o.calls));
  }
  g_sink = sink;
  return ns;
}

// ns per sample of body(threads) over batch rounds (one warm-up round first).
static std::vector<double> time_batch(const Options& o, long samples,
                                      const std::function<void()>& body) {
  body();
  std::vector<double> ns;
  for (int r = 0; r < o.batch_rounds; ++r) {
    auto t0 = Clock::now();
    body();
    auto t1 = Clock::now();
    ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / double(samples));
  }
  return ns;
}

int main(int argc, char** argv) {
  Options o = parse(argc, argv);
  pin::Model model;
  load_urdf_fixed_base(o.urdf, model);
  States s = read_states(o.states);
  if (model.nq != s.dof || model.nv != s.dof) {
    std::fprintf(stderr, "%s: Pinocchio has nq=%d nv=%d, the state file %d DoF\n",
                 o.urdf.c_str(), model.nq, model.nv, s.dof);
    return 1;
  }
  const int n = s.dof;
  // perm[k] = Pinocchio velocity index of file column k (joints mapped by name).
  std::vector<int> perm(n);
  for (int k = 0; k < n; ++k) {
    if (!model.existJointName(s.names[k])) {
      std::fprintf(stderr, "Pinocchio has no joint named %s\n", s.names[k].c_str());
      return 1;
    }
    auto id = model.getJointId(s.names[k]);
    if (model.joints[id].nv() != 1 || model.joints[id].nq() != 1) {
      std::fprintf(stderr, "joint %s is not 1-DoF in Pinocchio\n", s.names[k].c_str());
      return 1;
    }
    perm[k] = model.joints[id].idx_v();
  }
  // States in Pinocchio order, one Eigen vector per state.
  auto to_pin = [&](const std::vector<double>& flat) {
    std::vector<Eigen::VectorXd> out(s.n, Eigen::VectorXd(n));
    for (long i = 0; i < s.n; ++i)
      for (int k = 0; k < n; ++k) out[i][perm[k]] = flat[size_t(i) * n + k];
    return out;
  };
  auto Q = to_pin(s.q), QD = to_pin(s.qd), QDD = to_pin(s.qdd), TAU = to_pin(s.tau);
  const long single = std::min(o.single_states, s.n);

  pin::Data data(model);
  Eigen::VectorXd x(n);

  // The four algorithms on state k with a given Data; each returns one entry of its result.
  auto rnea = [&](pin::Data& d, long k) {
    return pin::rnea(model, d, Q[k], QD[k], QDD[k])[0];
  };
  auto crba = [&](pin::Data& d, long k) {
    return pin::crba(model, d, Q[k])(0, n - 1);
  };
  auto fd_crba = [&](pin::Data& d, long k, Eigen::VectorXd& y) {
    pin::nonLinearEffects(model, d, Q[k], QD[k]);
    pin::crba(model, d, Q[k]);
    pin::cholesky::decompose(model, d);
    y = TAU[k] - d.nle;
    pin::cholesky::solve(model, d, y);
    return y[0];
  };
  auto aba = [&](pin::Data& d, long k) {
    return pin::aba(model, d, Q[k], QD[k], TAU[k])[0];
  };

  struct Result {
    std::string name;
    std::vector<double> single, single_cpu, batch1, batchn;
  };
  std::vector<Result> results;
  int threads = 1;
#ifdef _OPENMP
  threads = omp_get_max_threads();
#endif
  std::vector<pin::Data> datas(threads, pin::Data(model));
  std::vector<Eigen::VectorXd> ys(threads, Eigen::VectorXd(n));
  std::vector<double> out(size_t(s.n) * n), out_m(size_t(s.n) * n * n);

  // Batch over all samples writing each result row, as a batch API would.
  auto batch = [&](int nthreads, const std::function<void(pin::Data&, Eigen::VectorXd&, long)>& one) {
    return [&, nthreads, one]() {
#ifdef _OPENMP
#pragma omp parallel for num_threads(nthreads) schedule(static, 64)
#endif
      for (long k = 0; k < s.n; ++k) {
        int t = 0;
#ifdef _OPENMP
        t = omp_get_thread_num();
#endif
        one(datas[t], ys[t], k);
      }
    };
  };
  auto row = [&](long k, const Eigen::VectorXd& v) {
    std::memcpy(&out[size_t(k) * n], v.data(), sizeof(double) * n);
  };
  std::function<void(pin::Data&, Eigen::VectorXd&, long)> b_rnea = [&](pin::Data& d, Eigen::VectorXd&, long k) {
    pin::rnea(model, d, Q[k], QD[k], QDD[k]);
    row(k, d.tau);
  };
  std::function<void(pin::Data&, Eigen::VectorXd&, long)> b_crba = [&](pin::Data& d, Eigen::VectorXd&, long k) {
    pin::crba(model, d, Q[k]);
    d.M.triangularView<Eigen::StrictlyLower>() = d.M.transpose().triangularView<Eigen::StrictlyLower>();
    std::memcpy(&out_m[size_t(k) * n * n], d.M.data(), sizeof(double) * n * n);
  };
  std::function<void(pin::Data&, Eigen::VectorXd&, long)> b_fd = [&](pin::Data& d, Eigen::VectorXd& y, long k) {
    fd_crba(d, k, y);
    row(k, y);
  };
  std::function<void(pin::Data&, Eigen::VectorXd&, long)> b_aba = [&](pin::Data& d, Eigen::VectorXd&, long k) {
    pin::aba(model, d, Q[k], QD[k], TAU[k]);
    row(k, d.ddq);
  };

  auto run = [&](const std::string& name, const std::function<double(long)>& f,
                 const std::function<void(pin::Data&, Eigen::VectorXd&, long)>& one) {
    Result r;
    r.name = name;
    r.single = time_single(o, single, f, &r.single_cpu);
    r.batch1 = time_batch(o, s.n, batch(1, one));
    r.batchn = time_batch(o, s.n, batch(threads, one));
    results.push_back(r);
  };
  run("rnea", [&](long k) { return rnea(data, k); }, b_rnea);
  run("crba", [&](long k) { return crba(data, k); }, b_crba);
  run("fd_crba", [&](long k) { return fd_crba(data, k, x); }, b_fd);
  run("aba", [&](long k) { return aba(data, k); }, b_aba);

  // Outputs of the first states, in file joint order.
  const long K = std::min(o.check, s.n);
  std::vector<double> o_tau, o_m, o_fd, o_aba;
  for (long i = 0; i < K; ++i) {
    pin::rnea(model, data, Q[i], QD[i], QDD[i]);
    for (int k = 0; k < n; ++k) o_tau.push_back(data.tau[perm[k]]);
    pin::crba(model, data, Q[i]);
    data.M.triangularView<Eigen::StrictlyLower>() = data.M.transpose().triangularView<Eigen::StrictlyLower>();
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) o_m.push_back(data.M(perm[a], perm[b]));
    fd_crba(data, i, x);
    for (int k = 0; k < n; ++k) o_fd.push_back(x[perm[k]]);
    pin::aba(model, data, Q[i], QD[i], TAU[i]);
    for (int k = 0; k < n; ++k) o_aba.push_back(data.ddq[perm[k]]);
  }
  {
    std::ofstream f(o.out, std::ios::binary);
    f << "rtout 1 " << K << " " << n << " pinocchio\n";
    for (auto* v : {&o_tau, &o_m, &o_fd, &o_aba})
      f.write(reinterpret_cast<const char*>(v->data()), std::streamsize(v->size() * sizeof(double)));
  }

  // JSON (same keys as the rigidtree timer).
  std::vector<std::string> order(n);
  for (pin::JointIndex j = 1; j < (pin::JointIndex)model.njoints; ++j)
    order[model.joints[j].idx_v()] = model.names[j];
  std::ofstream j(o.json);
  j.precision(17);
  auto list = [&](const std::vector<double>& v) {
    std::ostringstream s2;
    s2.precision(6);
    s2 << "[";
    for (size_t i = 0; i < v.size(); ++i) s2 << (i ? ", " : "") << v[i];
    return s2.str() + "]";
  };
  j << "{\n  \"engine\": \"pinocchio\",\n  \"version\": \"" << PINOCCHIO_VERSION << "\",\n";
#ifdef PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION
  j << "  \"build\": \"precompiled instantiations from the pin wheel\",\n";
#else
  j << "  \"build\": \"header-only, compiled with this program\",\n";
#endif
  j << "  \"model\": \"" << o.urdf << "\",\n  \"dof\": " << n << ",\n";
  j << "  \"threads\": " << threads << ",\n  \"batch_samples\": " << s.n << ",\n";
  j << "  \"joint_order\": [";
  for (int k = 0; k < n; ++k) j << (k ? ", " : "") << "\"" << order[k] << "\"";
  j << "],\n  \"algorithms\": {\n";
  for (size_t i = 0; i < results.size(); ++i) {
    const auto& r = results[i];
    j << "    \"" << r.name << "\": {\"ns_per_call\": " << median(r.single)
      << ", \"ns_per_call_cpu\": " << median(r.single_cpu)
      << ", \"ns_per_sample_batch\": " << median(r.batchn)
      << ", \"ns_per_sample_batch_1thread\": " << median(r.batch1)
      << ", \"rounds_ns_per_call\": " << list(r.single)
      << ", \"rounds_ns_per_call_cpu\": " << list(r.single_cpu) << "}" << (i + 1 < results.size() ? "," : "")
      << "\n";
  }
  j << "  }\n}\n";
  return 0;
}
