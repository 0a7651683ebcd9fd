// Pinocchio side of the floating-base section of benches/compare_pinocchio/run.py.
//
// Loads a URDF with a JointModelFreeFlyer root, reads the floating-base state file written by
// run.py, times RNEA, ABA and constraintDynamics with 6D contacts (RigidConstraintModel
// CONTACT_6D at the given frames, LOCAL; initConstraintDynamics once; ProximalSettings with one
// iteration and mu = 0), then writes the timings as JSON and the outputs of the first states for
// the result check.
//
// State file (rigidtree's conventions): one ASCII header line
// "rtfloat 1 N NQ NV name_0 ... name_{NV-7}\n" (the joints after the base), then row-major
// blocks of little-endian f64: q (N x NQ: x y z qx qy qz qw, joints), v (N x NV: the base's
// [w; v] in the base frame, joints), tau (N x NV: the base's [n; f], joints). Pinocchio's
// free-flyer velocity and wrench are [v; w] and [f; n] in the same frame: swapped here.
// Output file: header "rtfout 1 K NV M pinocchio\n", then in rigidtree's conventions and file
// joint order: tau = RNEA(q, v, a = the tau block read as accelerations) (K x NV),
// qdd = ABA(q, v, tau) (K x NV), qdd = constraintDynamics(q, v, tau) (K x NV), its forces (K x M,
// per contact [n; f] in the contact frame).
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/constrained-dynamics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace pin = pinocchio;

void load_urdf_free_flyer(const std::string& path, pinocchio::Model& model);
using Clock = std::chrono::steady_clock;

struct Options {
  std::string urdf, states, json, out, contacts;
  int rounds = 7;
  long calls = 20000;
  long single_states = 256;
  double warmup_ms = 200;
  long check = 64;
};

static void usage() {
  std::fprintf(stderr,
               "usage: pinocchio_floating --urdf F --states F --json F --out F --contacts A,B "
               "[--rounds R] [--calls C] [--single-states M] [--warmup-ms W] [--check K]\n");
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
    else if (a == "--contacts") o.contacts = v;
    else if (a == "--rounds") o.rounds = std::stoi(v);
    else if (a == "--calls") o.calls = std::stol(v);
    else if (a == "--single-states") o.single_states = std::stol(v);
    else if (a == "--warmup-ms") o.warmup_ms = std::stod(v);
    else if (a == "--check") o.check = std::stol(v);
    else if (a == "--batch-rounds") {}  // accepted for symmetry with the fixed-base timer
    else usage();
  }
  if (o.urdf.empty() || o.states.empty() || o.json.empty() || o.out.empty() || o.contacts.empty())
    usage();
  return o;
}

struct States {
  long n = 0;
  int nq = 0, nv = 0;
  std::vector<std::string> names;
  std::vector<double> q, v, tau;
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
  h >> magic >> version >> s.n >> s.nq >> s.nv;
  if (magic != "rtfloat" || version != 1) throw std::runtime_error(path + ": not a floating state file");
  s.names.resize(s.nv - 6);
  for (auto& n : s.names) h >> n;
  s.q.resize(size_t(s.n) * s.nq);
  s.v.resize(size_t(s.n) * s.nv);
  s.tau.resize(size_t(s.n) * s.nv);
  for (auto* b : {&s.q, &s.v, &s.tau})
    f.read(reinterpret_cast<char*>(b->data()), std::streamsize(b->size() * sizeof(double)));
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

int main(int argc, char** argv) {
  Options o = parse(argc, argv);
  pin::Model model;
  load_urdf_free_flyer(o.urdf, model);
  model.gravity.linear(Eigen::Vector3d(0, 0, -9.81));
  States s = read_states(o.states);
  if (model.nq != s.nq || model.nv != s.nv) {
    std::fprintf(stderr, "%s: Pinocchio has nq=%d nv=%d, the state file nq=%d nv=%d\n",
                 o.urdf.c_str(), model.nq, model.nv, s.nq, s.nv);
    return 1;
  }
  const int nq = s.nq, nv = s.nv, nj = nv - 6;
  // File joint k -> Pinocchio q and v index; the base block is 0..7 / 0..6 in both.
  std::vector<int> pq(nj), pv(nj);
  for (int k = 0; k < nj; ++k) {
    if (!model.existJointName(s.names[k])) {
      std::fprintf(stderr, "Pinocchio has no joint named %s\n", s.names[k].c_str());
      return 1;
    }
    auto id = model.getJointId(s.names[k]);
    pq[k] = model.joints[id].idx_q();
    pv[k] = model.joints[id].idx_v();
  }
  auto q_pin = [&](long i) {
    Eigen::VectorXd x(nq);
    const double* r = &s.q[size_t(i) * nq];
    for (int c = 0; c < 7; ++c) x[c] = r[c];
    for (int k = 0; k < nj; ++k) x[pq[k]] = r[7 + k];
    return x;
  };
  // [w; v] (ours) -> [v; w] (Pinocchio), joints by name.
  auto v_pin = [&](const std::vector<double>& block, long i) {
    Eigen::VectorXd x(nv);
    const double* r = &block[size_t(i) * nv];
    for (int c = 0; c < 3; ++c) { x[c] = r[3 + c]; x[3 + c] = r[c]; }
    for (int k = 0; k < nj; ++k) x[pv[k]] = r[6 + k];
    return x;
  };
  auto v_ours = [&](const Eigen::VectorXd& x, std::vector<double>& out) {
    for (int c = 0; c < 3; ++c) out.push_back(x[3 + c]);
    for (int c = 0; c < 3; ++c) out.push_back(x[c]);
    for (int k = 0; k < nj; ++k) out.push_back(x[pv[k]]);
  };
  std::vector<Eigen::VectorXd> Q, V, TAU;
  for (long i = 0; i < s.n; ++i) {
    Q.push_back(q_pin(i));
    V.push_back(v_pin(s.v, i));
    TAU.push_back(v_pin(s.tau, i));
  }
  // Contacts.
  PINOCCHIO_STD_VECTOR_WITH_EIGEN_ALLOCATOR(pin::RigidConstraintModel) cmodels;
  PINOCCHIO_STD_VECTOR_WITH_EIGEN_ALLOCATOR(pin::RigidConstraintData) cdatas;
  std::vector<std::string> contact_names;
  {
    std::stringstream ss(o.contacts);
    std::string name;
    while (std::getline(ss, name, ',')) {
      if (!model.existFrame(name)) {
        std::fprintf(stderr, "Pinocchio has no frame named %s\n", name.c_str());
        return 1;
      }
      const auto& fr = model.frames[model.getFrameId(name)];
      cmodels.push_back(pin::RigidConstraintModel(pin::CONTACT_6D, model, fr.parentJoint,
                                                  fr.placement, pin::LOCAL));
      cdatas.push_back(pin::RigidConstraintData(cmodels.back()));
      contact_names.push_back(name);
    }
  }
  const int m = 6 * int(cmodels.size());
  pin::Data data(model);
  pin::initConstraintDynamics(model, data, cmodels, cdatas);
  pin::ProximalSettings prox(1e-12, 0.0, 1);
  const long single = std::min(o.single_states, s.n);

  struct Result {
    std::string name;
    std::vector<double> single, cpu;
  };
  std::vector<Result> results;
  auto run = [&](const std::string& name, const std::function<double(long)>& f) {
    Result r;
    r.name = name;
    r.single = time_single(o, single, f, &r.cpu);
    results.push_back(r);
  };
  // RNEA with the tau block as accelerations (any values do).
  run("rnea", [&](long k) { return pin::rnea(model, data, Q[k], V[k], TAU[k])[0]; });
  run("aba", [&](long k) { return pin::aba(model, data, Q[k], V[k], TAU[k])[0]; });
  run("contact_dynamics", [&](long k) {
    return pin::constraintDynamics(model, data, Q[k], V[k], TAU[k], cmodels, cdatas, prox)[0];
  });

  const long K = std::min(o.check, s.n);
  std::vector<double> o_tau, o_aba, o_cd, o_f;
  for (long i = 0; i < K; ++i) {
    v_ours(pin::rnea(model, data, Q[i], V[i], TAU[i]), o_tau);
    v_ours(pin::aba(model, data, Q[i], V[i], TAU[i]), o_aba);
    v_ours(pin::constraintDynamics(model, data, Q[i], V[i], TAU[i], cmodels, cdatas, prox), o_cd);
    for (int c = 0; c < m / 6; ++c) {
      const auto lam = data.lambda_c.segment<6>(6 * c);  // [f; n]
      for (int j = 0; j < 3; ++j) o_f.push_back(lam[3 + j]);
      for (int j = 0; j < 3; ++j) o_f.push_back(lam[j]);
    }
  }
  {
    std::ofstream f(o.out, std::ios::binary);
    f << "rtfout 1 " << K << " " << nv << " " << m << " pinocchio\n";
    for (auto* b : {&o_tau, &o_aba, &o_cd, &o_f})
      f.write(reinterpret_cast<const char*>(b->data()), std::streamsize(b->size() * sizeof(double)));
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
  j << "  \"model\": \"" << o.urdf << "\",\n  \"nq\": " << nq << ",\n  \"nv\": " << nv << ",\n";
  j << "  \"contacts\": \"" << o.contacts << "\",\n  \"algorithms\": {\n";
  for (size_t i = 0; i < results.size(); ++i) {
    const auto& r = results[i];
    j << "    \"" << r.name << "\": {\"ns_per_call\": " << median(r.single)
      << ", \"ns_per_call_cpu\": " << median(r.cpu) << ", \"rounds_ns_per_call\": " << list(r.single)
      << ", \"rounds_ns_per_call_cpu\": " << list(r.cpu) << "}"
      << (i + 1 < results.size() ? "," : "") << "\n";
  }
  j << "  }\n}\n";
  return 0;
}
