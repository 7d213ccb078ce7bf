// Times Pinocchio's algorithms on one URDF robot, the same way `cargo xtask bench --vs pinocchio`
// times modex's (xtask/src/bench.rs, `time_per_call`): S precomputed states, a calibrated
// number of passes over them, K timed repetitions, and per algorithm the minimum over the
// repetitions of the mean time per call, in nanoseconds. Prints one JSON object on stdout.
//
// Usage: pinocchio_timing ROBOT.urdf [--states FILE] [--reps K] [--rep-seconds T] [--quick]
//
// FILE (written by the xtask) holds "S n" and then S rows each of q, v, a and tau with one value
// per degree of freedom, in the URDF's joint order; an angle of a continuous joint (nq = 2 in
// Pinocchio) becomes (cos, sin). Without --states, S = 64 states are drawn here from a fixed
// seed: q uniform within the limits (continuous joints in [-pi, pi)), v, a, tau in [-1, 1).
//
// Build (see xtask/src/bench.rs, `compile_pinocchio`): g++ -O3 -march=native -DNDEBUG -std=c++17
// against the headers of the pip wheels (pin, cmeel-boost, cmeel-eigen), header-only for the
// algorithms, linking libpinocchio_parsers only for the URDF parser.

#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

// Every heap block 64-byte aligned. The wheels' layout needs EIGEN_MAX_ALIGN_BYTES=16 (see
// xtask/src/bench.rs, `cxx_flags`), yet with -march=native Eigen's matrix product packs its
// blocks with aligned 32-byte stores into buffers it allocated with that 16-byte promise: the
// n × n products of computeABADerivatives (−M⁻¹ ∂τ/∂q) crash on hyper-100 whenever malloc hands
// out a block that is 16- but not 32-byte aligned. Replacing malloc in this program (the
// dynamic linker binds the parser library's and Eigen's calls to it too) keeps the layout and
// makes the promise true; glibc's free accepts memalign's blocks.
extern "C" {
void *__libc_memalign(size_t alignment, size_t size);
void __libc_free(void *p);
void *malloc(size_t size) noexcept { return __libc_memalign(64, size); }
void free(void *p) noexcept { __libc_free(p); }
void *calloc(size_t count, size_t size) noexcept {
  if (size != 0 && count > static_cast<size_t>(-1) / size) {
    return nullptr;
  }
  void *p = malloc(count * size);
  if (p != nullptr) {
    std::memset(p, 0, count * size);
  }
  return p;
}
void *realloc(void *p, size_t size) noexcept {
  if (p == nullptr) {
    return malloc(size);
  }
  if (size == 0) {
    free(p);
    return nullptr;
  }
  void *q = malloc(size);
  if (q != nullptr) {
    std::memcpy(q, p, std::min(size, malloc_usable_size(p)));
    free(p);
  }
  return q;
}
}

namespace {

using Clock = std::chrono::steady_clock;
using Vec = Eigen::VectorXd;

// Makes the compiler assume `value` is read and all memory written: the result of every call
// escapes, so no call is elided or hoisted (the C++ counterpart of std::hint::black_box).
template <class T> inline void escape(T const &value) {
  asm volatile("" : : "r"(&value) : "memory");
}

struct States {
  int count = 0;
  std::vector<Vec> q, v, a, tau;
};

// One pass: `outer` times over all states. Returns seconds.
template <class F> double pass(F &f, long outer, int count) {
  const auto t0 = Clock::now();
  for (long o = 0; o < outer; ++o) {
    for (int k = 0; k < count; ++k) {
      f(k);
    }
  }
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Mirror of `time_per_call` in xtask/src/bench.rs: calibrate (doubling the passes until one
// takes a quarter of `rep_seconds`, which also warms up), scale to `rep_seconds`, run one
// untimed pass, then `reps` timed passes; the minimum mean time per call in ns.
template <class F> double time_per_call(F f, int count, int reps, double rep_seconds) {
  long outer = 1;
  double dt = 0.0;
  for (;;) {
    dt = pass(f, outer, count);
    if (dt >= 0.25 * rep_seconds || outer >= (1L << 40)) {
      break;
    }
    outer *= 2;
  }
  outer = std::max(1L, static_cast<long>(std::llround(static_cast<double>(outer) * rep_seconds /
                                                      std::max(dt, 1e-9))));
  pass(f, outer, count);
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < reps; ++r) {
    const double t = pass(f, outer, count);
    best = std::min(best, t / (static_cast<double>(outer) * count));
  }
  return best * 1e9;
}

// Configuration vector of Pinocchio from one value per degree of freedom.
Vec to_configuration(const pinocchio::Model &model, const Vec &per_dof) {
  Vec q = pinocchio::neutral(model);
  for (pinocchio::JointIndex j = 1; j < static_cast<pinocchio::JointIndex>(model.njoints); ++j) {
    const int iq = model.idx_qs[j], iv = model.idx_vs[j];
    const int nq = model.nqs[j], nv = model.nvs[j];
    if (nq == 2 && nv == 1) {
      q[iq] = std::cos(per_dof[iv]);
      q[iq + 1] = std::sin(per_dof[iv]);
    } else if (nq == nv) {
      q.segment(iq, nq) = per_dof.segment(iv, nv);
    } else {
      throw std::runtime_error("unsupported joint type " + model.joints[j].shortname());
    }
  }
  return q;
}

States read_states(const pinocchio::Model &model, const std::string &path) {
  std::ifstream in(path);
  if (!in) {
    throw std::runtime_error("cannot read " + path);
  }
  States s;
  int n = 0;
  in >> s.count >> n;
  if (!in || s.count <= 0 || n != model.nv) {
    throw std::runtime_error(path + ": header must be 'S n' with n = nv = " +
                             std::to_string(model.nv));
  }
  auto rows = [&](std::vector<Vec> &out) {
    for (int k = 0; k < s.count; ++k) {
      Vec x(n);
      for (int i = 0; i < n; ++i) {
        in >> x[i];
      }
      if (!in) {
        throw std::runtime_error(path + ": too few values");
      }
      out.push_back(x);
    }
  };
  std::vector<Vec> q_dof;
  rows(q_dof);
  rows(s.v);
  rows(s.a);
  rows(s.tau);
  for (const auto &x : q_dof) {
    s.q.push_back(to_configuration(model, x));
  }
  return s;
}

States draw_states(const pinocchio::Model &model, int count) {
  std::mt19937_64 rng(0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  States s;
  s.count = count;
  for (int k = 0; k < count; ++k) {
    Vec q_dof(model.nv);
    for (pinocchio::JointIndex j = 1; j < static_cast<pinocchio::JointIndex>(model.njoints);
         ++j) {
      const int iq = model.idx_qs[j], iv = model.idx_vs[j];
      for (int d = 0; d < model.nvs[j]; ++d) {
        const double u = unit(rng);
        if (model.nqs[j] == 2 && model.nvs[j] == 1) {
          q_dof[iv] = -M_PI + 2.0 * M_PI * u;
        } else {
          const double lo = model.lowerPositionLimit[iq + d];
          const double hi = model.upperPositionLimit[iq + d];
          q_dof[iv + d] = std::isfinite(lo) && std::isfinite(hi) ? lo + (hi - lo) * u
                                                                 : -M_PI + 2.0 * M_PI * u;
        }
      }
    }
    s.q.push_back(to_configuration(model, q_dof));
    auto sym = [&]() {
      Vec x(model.nv);
      for (int i = 0; i < model.nv; ++i) {
        x[i] = 2.0 * unit(rng) - 1.0;
      }
      return x;
    };
    s.v.push_back(sym());
    s.a.push_back(sym());
    s.tau.push_back(sym());
  }
  return s;
}

std::string json_vec(const Eigen::Ref<const Eigen::VectorXd> &x) {
  std::ostringstream o;
  o.precision(17);
  o << '[';
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    o << (i ? "," : "") << x[i];
  }
  o << ']';
  return o.str();
}

int usage() {
  std::cerr << "usage: pinocchio_timing ROBOT.urdf [--states FILE] [--reps K] "
               "[--rep-seconds T] [--quick]\n";
  return 2;
}

} // namespace

int main(int argc, char **argv) {
  std::string urdf, states_file;
  int reps = 10;
  double rep_seconds = 0.015;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--states" && i + 1 < argc) {
      states_file = argv[++i];
    } else if (arg == "--reps" && i + 1 < argc) {
      reps = std::atoi(argv[++i]);
    } else if (arg == "--rep-seconds" && i + 1 < argc) {
      rep_seconds = std::atof(argv[++i]);
    } else if (arg == "--quick") {
      reps = 5;
      rep_seconds = 0.004;
    } else if (!arg.empty() && arg[0] != '-' && urdf.empty()) {
      urdf = arg;
    } else {
      return usage();
    }
  }
  if (urdf.empty() || reps <= 0 || !(rep_seconds > 0.0)) {
    return usage();
  }
  try {
    pinocchio::Model model;
    pinocchio::urdf::buildModel(urdf, model);
    pinocchio::Data data(model);
    const std::string tool_name = "tool";
    if (!model.existFrame(tool_name)) {
      throw std::runtime_error(urdf + ": no frame named `tool`");
    }
    const pinocchio::FrameIndex tool = model.getFrameId(tool_name);
    const States s = states_file.empty() ? draw_states(model, 64) : read_states(model, states_file);
    const int S = s.count;
    pinocchio::Data::Matrix6x J = pinocchio::Data::Matrix6x::Zero(6, model.nv);
    Eigen::MatrixXd gravity_dq = Eigen::MatrixXd::Zero(model.nv, model.nv);

    std::ostringstream out;
    out.precision(17);
    out << "{\"pinocchio_version\":\"" << PINOCCHIO_VERSION << "\",\"compiler\":\"g++ "
        << __VERSION__ << "\",\"robot\":\"" << model.name << "\",\"nq\":" << model.nq
        << ",\"nv\":" << model.nv << ",\"states\":" << S << ",\"reps\":" << reps
        << ",\"rep_seconds\":" << rep_seconds << ",\"ns_per_call\":{";
    bool first = true;
    // Each algorithm is its own lambda type, so `time_per_call` is instantiated (and the call
    // inlined) per algorithm, as the Rust closures are: no indirect call in the timed loop.
    auto record = [&](const char *name, auto f) {
      const double ns = time_per_call(f, S, reps, rep_seconds);
      out << (first ? "" : ",") << '"' << name << "\":" << ns;
      first = false;
    };
    using pinocchio::Convention;
    record("fk_tool_pose", [&](int k) {
      pinocchio::forwardKinematics(model, data, s.q[k]);
      pinocchio::updateFramePlacement(model, data, tool);
      escape(data.oMf[tool]);
    });
    record("fk_all_frames", [&](int k) {
      pinocchio::forwardKinematics(model, data, s.q[k]);
      escape(data.oMi.back());
    });
    record("fk_jacobian_space", [&](int k) {
      // FK and all joint Jacobians in one pass, then the tool's spatial (WORLD) Jacobian.
      pinocchio::computeJointJacobians(model, data, s.q[k]);
      pinocchio::getFrameJacobian(model, data, tool, pinocchio::WORLD, J);
      escape(J);
    });
    record("rnea", [&](int k) { escape(pinocchio::rnea(model, data, s.q[k], s.v[k], s.a[k])); });
    record("crba", [&](int k) { escape(pinocchio::crba(model, data, s.q[k])); });
    record("crba_world",
           [&](int k) { escape(pinocchio::crba(model, data, s.q[k], Convention::WORLD)); });
    record("aba", [&](int k) { escape(pinocchio::aba(model, data, s.q[k], s.v[k], s.tau[k])); });
    record("aba_world", [&](int k) {
      escape(pinocchio::aba(model, data, s.q[k], s.v[k], s.tau[k], Convention::WORLD));
    });
    record("nonlinear_effects",
           [&](int k) { escape(pinocchio::nonLinearEffects(model, data, s.q[k], s.v[k])); });
    record("generalized_gravity",
           [&](int k) { escape(pinocchio::computeGeneralizedGravity(model, data, s.q[k])); });
    record("coriolis_matrix",
           [&](int k) { escape(pinocchio::computeCoriolisMatrix(model, data, s.q[k], s.v[k])); });
    record("rnea_derivatives", [&](int k) {
      pinocchio::computeRNEADerivatives(model, data, s.q[k], s.v[k], s.a[k]);
      escape(data.dtau_dq);
      escape(data.dtau_dv);
    });
    record("aba_derivatives", [&](int k) {
      pinocchio::computeABADerivatives(model, data, s.q[k], s.v[k], s.tau[k]);
      escape(data.ddq_dq);
      escape(data.ddq_dv);
      escape(data.Minv);
    });
    record("minverse", [&](int k) { escape(pinocchio::computeMinverse(model, data, s.q[k])); });
    record("gravity_derivative", [&](int k) {
      pinocchio::computeGeneralizedGravityDerivatives(model, data, s.q[k], gravity_dq);
      escape(gravity_dq);
    });
    out << "},";

    // Values at state 0, for the xtask to check that both libraries compute the same thing.
    pinocchio::forwardKinematics(model, data, s.q[0]);
    pinocchio::updateFramePlacement(model, data, tool);
    out << "\"check\":{\"tool_position\":" << json_vec(data.oMf[tool].translation());
    J.setZero();
    pinocchio::computeJointJacobians(model, data, s.q[0]);
    pinocchio::getFrameJacobian(model, data, tool, pinocchio::WORLD, J);
    out << ",\"jacobian_last_column\":" << json_vec(J.col(model.nv - 1));
    out << ",\"rnea\":" << json_vec(pinocchio::rnea(model, data, s.q[0], s.v[0], s.a[0]));
    Eigen::MatrixXd M = pinocchio::crba(model, data, s.q[0]);
    M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
    out << ",\"crba_first_row\":" << json_vec(M.row(0).transpose());
    out << ",\"aba\":" << json_vec(pinocchio::aba(model, data, s.q[0], s.v[0], s.tau[0]));
    out << ",\"generalized_gravity\":"
        << json_vec(pinocchio::computeGeneralizedGravity(model, data, s.q[0]));
    const Eigen::MatrixXd C = pinocchio::computeCoriolisMatrix(model, data, s.q[0], s.v[0]);
    out << ",\"coriolis_first_row\":" << json_vec(C.row(0).transpose());
    pinocchio::computeRNEADerivatives(model, data, s.q[0], s.v[0], s.a[0]);
    out << ",\"rnea_dq_first_row\":" << json_vec(data.dtau_dq.row(0).transpose());
    pinocchio::computeABADerivatives(model, data, s.q[0], s.v[0], s.tau[0]);
    out << ",\"aba_dq_first_row\":" << json_vec(data.ddq_dq.row(0).transpose());
    // computeMinverse fills the upper triangle, which holds all of the first row.
    out << ",\"minverse_first_row\":"
        << json_vec(pinocchio::computeMinverse(model, data, s.q[0]).row(0).transpose());
    pinocchio::computeGeneralizedGravityDerivatives(model, data, s.q[0], gravity_dq);
    out << ",\"gravity_dq_first_row\":" << json_vec(gravity_dq.row(0).transpose());
    out << "}}";
    std::cout << out.str() << std::endl;
  } catch (const std::exception &e) {
    std::cerr << "pinocchio_timing: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
