// Pinocchio side of the derivative comparison (benches/compare_pinocchio/derivatives.py):
// computeRNEADerivatives and computeABADerivatives on the shared states, timed like
// pinocchio_bench.cpp times the other algorithms (median ns per call over rounds, wall and
// thread CPU; batch loops over all states writing the three n x n results per sample, one
// thread and all OpenMP threads), plus the outputs of the first states for the result check.
//
// Output file: header line "rtderiv 1 K DOF pinocchio\n", then six K x DOF x DOF row-major
// blocks in file joint order: dtau_dq, dtau_dv, M (at q, v, a) and ddq_dq, ddq_dv, Minv (at
// q, v, tau); Pinocchio fills only the upper triangle of M and Minv, symmetrised here.
#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/multibody.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pin = pinocchio;
using Clock = std::chrono::steady_clock;

// pinocchio_load.cpp
void load_urdf_fixed_base(const std::string& path, pinocchio::Model& model);

struct Options {
  std::string urdf, states, json, out;
  int rounds = 7;
  long calls = 20000;
  long single_states = 256;
  double warmup_ms = 200;
  int batch_rounds = 5;
  long check = 64;
};

static Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i + 1 < argc; i += 2) {
    std::string a = argv[i], v = argv[i + 1];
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
    else { std::fprintf(stderr, "unknown option %s\n", a.c_str()); std::exit(2); }
  }
  if (o.urdf.empty() || o.states.empty() || o.json.empty() || o.out.empty()) {
    std::fprintf(stderr, "usage: pinocchio_derivatives --urdf F --states F --json F --out F [...]\n");
    std::exit(2);
  }
  return o;
}

struct States {
  long n = 0;
  int dof = 0;
  std::vector<std::string> names;
  std::vector<double> q, qd, qdd, tau;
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

static double thread_cpu_ns() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e9 + double(t.tv_nsec);
}

static volatile double g_sink;

static void time_single(const Options& o, long states, const std::function<double(long)>& f,
                        std::vector<double>* wall, std::vector<double>* cpu) {
  double sink = 0;
  auto t_end = Clock::now() + std::chrono::microseconds(long(o.warmup_ms * 1000));
  long k = 0;
  while (Clock::now() < t_end)
    for (int i = 0; i < 100; ++i) { sink += f(k); k = (k + 1) % states; }
  for (int r = 0; r < o.rounds; ++r) {
    k = 0;
    double c0 = thread_cpu_ns();
    auto t0 = Clock::now();
    for (long i = 0; i < o.calls; ++i) {
      sink += f(k);
      if (++k == states) k = 0;
    }
    auto t1 = Clock::now();
    wall->push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / double(o.calls));
    cpu->push_back((thread_cpu_ns() - c0) / double(o.calls));
  }
  g_sink = sink;
}

static std::vector<double> time_batch(const Options& o, long samples, const std::function<void()>& body) {
  body();
  std::vector<double> ns;
  for (int r = 0; r < o.batch_rounds; ++r) {
    auto t0 = Clock::now();
    body();
    ns.push_back(std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / double(samples));
  }
  return ns;
}

int main(int argc, char** argv) {
  Options o = parse(argc, argv);
  pin::Model model;
  load_urdf_fixed_base(o.urdf, model);
  States s = read_states(o.states);
  if (model.nq != s.dof || model.nv != s.dof) {
    std::fprintf(stderr, "%s: Pinocchio has nq=%d nv=%d, the state file %d DoF\n", o.urdf.c_str(),
                 model.nq, model.nv, s.dof);
    return 1;
  }
  const int n = s.dof;
  std::vector<int> perm(n);
  for (int k = 0; k < n; ++k) {
    if (!model.existJointName(s.names[k])) {
      std::fprintf(stderr, "Pinocchio has no joint named %s\n", s.names[k].c_str());
      return 1;
    }
    perm[k] = model.joints[model.getJointId(s.names[k])].idx_v();
  }
  auto to_pin = [&](const std::vector<double>& flat) {
    std::vector<Eigen::VectorXd> out(s.n, Eigen::VectorXd(n));
    for (long i = 0; i < s.n; ++i)
      for (int k = 0; k < n; ++k) out[i][perm[k]] = flat[size_t(i) * n + k];
    return out;
  };
  auto Q = to_pin(s.q), QD = to_pin(s.qd), QDD = to_pin(s.qdd), TAU = to_pin(s.tau);
  const long single = std::min(o.single_states, s.n);
  int threads = 1;
#ifdef _OPENMP
  threads = omp_get_max_threads();
#endif
  pin::Data data(model);
  std::vector<pin::Data> datas(threads, pin::Data(model));
  std::vector<double> out(size_t(s.n) * 3 * n * n);
  const size_t nn = size_t(n) * n;

  auto rnea_d = [&](pin::Data& d, long k) {
    pin::computeRNEADerivatives(model, d, Q[k], QD[k], QDD[k]);
  };
  auto aba_d = [&](pin::Data& d, long k) {
    pin::computeABADerivatives(model, d, Q[k], QD[k], TAU[k]);
  };
  // A batch writes the three results of every sample (column-major copies), as a batch API.
  auto batch = [&](int nthreads, bool aba) {
    return [&, nthreads, aba]() {
#ifdef _OPENMP
#pragma omp parallel for num_threads(nthreads) schedule(static, 64)
#endif
      for (long k = 0; k < s.n; ++k) {
        int t = 0;
#ifdef _OPENMP
        t = omp_get_thread_num();
#endif
        pin::Data& d = datas[t];
        double* dst = &out[size_t(k) * 3 * nn];
        if (aba) {
          aba_d(d, k);
          std::memcpy(dst, d.ddq_dq.data(), sizeof(double) * nn);
          std::memcpy(dst + nn, d.ddq_dv.data(), sizeof(double) * nn);
          std::memcpy(dst + 2 * nn, d.Minv.data(), sizeof(double) * nn);
        } else {
          rnea_d(d, k);
          std::memcpy(dst, d.dtau_dq.data(), sizeof(double) * nn);
          std::memcpy(dst + nn, d.dtau_dv.data(), sizeof(double) * nn);
          std::memcpy(dst + 2 * nn, d.M.data(), sizeof(double) * nn);
        }
      }
    };
  };

  struct Result {
    std::string name;
    std::vector<double> single, single_cpu, batch1, batchn;
  };
  std::vector<Result> results;
  for (bool aba : {false, true}) {
    Result r;
    r.name = aba ? "aba-derivatives" : "rnea-derivatives";
    time_single(o, single, [&](long k) {
      if (aba) { aba_d(data, k); return data.ddq_dq(0, 0); }
      rnea_d(data, k);
      return data.dtau_dq(0, 0);
    }, &r.single, &r.single_cpu);
    r.batch1 = time_batch(o, s.n, batch(1, aba));
    r.batchn = time_batch(o, s.n, batch(threads, aba));
    results.push_back(r);
  }

  // Outputs of the first states, file joint order.
  const long K = std::min(o.check, s.n);
  std::vector<double> blocks[6];
  auto push = [&](std::vector<double>& dst, const Eigen::MatrixXd& m) {
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) dst.push_back(m(perm[a], perm[b]));
  };
  auto sym = [](Eigen::MatrixXd m) {
    m.triangularView<Eigen::StrictlyLower>() = m.transpose().triangularView<Eigen::StrictlyLower>();
    return m;
  };
  for (long i = 0; i < K; ++i) {
    rnea_d(data, i);
    push(blocks[0], data.dtau_dq);
    push(blocks[1], data.dtau_dv);
    push(blocks[2], sym(data.M));
    aba_d(data, i);
    push(blocks[3], data.ddq_dq);
    push(blocks[4], data.ddq_dv);
    push(blocks[5], sym(data.Minv));
  }
  {
    std::ofstream f(o.out, std::ios::binary);
    f << "rtderiv 1 " << K << " " << n << " pinocchio\n";
    for (auto& v : blocks)
      f.write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size() * sizeof(double)));
  }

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
  j << "  \"build\": \"header-only, compiled with this program\",\n";
  j << "  \"dof\": " << n << ",\n  \"threads\": " << threads << ",\n  \"batch_samples\": " << s.n << ",\n";
  j << "  \"algorithms\": {\n";
  for (size_t i = 0; i < results.size(); ++i) {
    const auto& r = results[i];
    j << "    \"" << r.name << "\": {\"ns_per_call\": " << median(r.single)
      << ", \"ns_per_call_cpu\": " << median(r.single_cpu)
      << ", \"ns_per_sample_batch\": " << median(r.batchn)
      << ", \"ns_per_sample_batch_1thread\": " << median(r.batch1)
      << ", \"rounds_ns_per_call\": " << list(r.single)
      << ", \"rounds_ns_per_call_cpu\": " << list(r.single_cpu) << "}"
      << (i + 1 < results.size() ? "," : "") << "\n";
  }
  j << "  }\n}\n";
  return 0;
}
