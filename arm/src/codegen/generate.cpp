#include "codegen/generate.hpp"

#include <cctype>
#include <stdexcept>

#include "codegen/emit.hpp"
#include "codegen/trig_source.hpp"

namespace chessarm::arm::codegen {
namespace {

std::vector<Sym> inputs(const std::string& name, int n) {
  std::vector<Sym> v;
  v.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) v.push_back(Sym::input(name + "[" + std::to_string(i) + "]"));
  return v;
}

std::vector<Output> outputs(const std::string& name, const std::vector<Sym>& v) {
  std::vector<Output> out;
  for (std::size_t i = 0; i < v.size(); ++i) out.push_back({name + "[" + std::to_string(i) + "]",
                                                            v[i].id});
  return out;
}

GeneratedFunction make(const Graph& g, std::string name, const std::string& params,
                       const std::vector<std::string>& used_params, std::string doc,
                       const std::vector<Output>& outs, bool fast_trig) {
  GeneratedFunction f;
  f.name = std::move(name);
  f.declaration = "void " + f.name + "(" + params + ") noexcept";
  std::vector<int> roots;
  roots.reserve(outs.size());
  for (const auto& o : outs) roots.push_back(o.node);
  f.ops = g.count(roots);
  f.doc = std::move(doc);
  for (const auto& p : used_params) f.body += "  (void)" + p + ";\n";
  f.body += emit_body(g, outs, "  ", fast_trig ? "fused_sincos" : "",
                      fast_trig ? "batch_sincos" : "");
  return f;
}

std::string ops_text(const OpCount& c) {
  std::string t = std::to_string(c.mul) + " mul, " + std::to_string(c.add + c.sub) + " add/sub, " +
                  std::to_string(c.neg) + " neg, ";
  if (c.div > 0) t += std::to_string(c.div) + " div, ";
  return t + std::to_string(c.sin) + " sin, " + std::to_string(c.cos) + " cos";
}

// x = M^-1 b for a symmetric positive definite M (n x n, column-major) by LDL^T without
// pivoting (Golub & Van Loan, "Matrix Computations", 4th ed., Algorithm 4.1.2): the mass
// matrix of a serial arm with massive links is positive definite, so no pivot is needed.
std::vector<Sym> ldlt_solve(int n, const std::vector<Sym>& M, const std::vector<Sym>& b) {
  const auto at = [n](int r, int c) {
    return static_cast<std::size_t>(c) * static_cast<std::size_t>(n) + static_cast<std::size_t>(r);
  };
  std::vector<Sym> L(static_cast<std::size_t>(n * n)), LD(L.size()),
      invD(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    Sym d = M[at(j, j)];
    for (int k = 0; k < j; ++k) d = d - L[at(j, k)] * LD[at(j, k)];
    invD[static_cast<std::size_t>(j)] = Sym(1.0) / d;
    for (int i = j + 1; i < n; ++i) {
      Sym v = M[at(i, j)];
      for (int k = 0; k < j; ++k) v = v - L[at(i, k)] * LD[at(j, k)];
      LD[at(i, j)] = v;  // L(i, j) D(j)
      L[at(i, j)] = v * invD[static_cast<std::size_t>(j)];
    }
  }
  std::vector<Sym> x(b);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < i; ++k)
      x[static_cast<std::size_t>(i)] -= L[at(i, k)] * x[static_cast<std::size_t>(k)];
  }
  for (int i = 0; i < n; ++i) x[static_cast<std::size_t>(i)] *= invD[static_cast<std::size_t>(i)];
  for (int i = n - 1; i >= 0; --i) {
    for (int k = i + 1; k < n; ++k)
      x[static_cast<std::size_t>(i)] -= L[at(k, i)] * x[static_cast<std::size_t>(k)];
  }
  return x;
}

// One SIMD kernel of inverse_dynamics_batch: inverse dynamics of every whole block of `lanes`
// consecutive states, one state per lane (GCC/Clang vector extensions), returning how many
// states it did. A block with an angle out of the polynomial's range goes through the scalar
// inverse_dynamics (libm fallback).
std::string batch_kernel(const Graph& g, const std::vector<Output>& tau_outs, int dof, int lanes,
                         const std::string& attr, const std::string& name,
                         const std::string& sincos_fn) {
  const std::string L = std::to_string(lanes);
  std::string b;
  b += attr + "std::size_t " + name +
       "(std::size_t count, const double* q, const double* qd, "
       "const double* qdd, double* tau) noexcept {\n";
  b +=
      "  typedef double lanes_d __attribute__((vector_size(" + std::to_string(8 * lanes) + ")));\n";
  b += "  typedef std::uint64_t lanes_u __attribute__((vector_size(" + std::to_string(8 * lanes) +
       ")));\n";
  b += "  constexpr auto kN = static_cast<std::size_t>(kDof);\n";
  b += "  constexpr std::size_t kLanes = " + L + ";\n";
  b += "  std::size_t s = 0;\n";
  b += "  for (; s + kLanes <= count; s += kLanes) {\n";
  b += "    const double* qb = q + s * kN;\n";
  b += "    const double* qdb = qd + s * kN;\n";
  b += "    const double* qddb = qdd + s * kN;\n";
  b += "    double* taub = tau + s * kN;\n";
  b += "    bool fast = true;\n";
  b += "    for (std::size_t k = 0; k < kLanes * kN; ++k) fast = fast & (std::fabs(qb[k]) < "
       "1.0e5);\n";
  b += "    if (!fast) {  // huge or NaN angles: the scalar path (libm fallback)\n";
  b += "      for (std::size_t l = 0; l < kLanes; ++l) {\n";
  b += "        inverse_dynamics(qb + l * kN, qdb + l * kN, qddb + l * kN, taub + l * kN);\n";
  b += "      }\n      continue;\n    }\n";
  for (const char* in : {"q", "qd", "qdd"}) {
    const std::string v = std::string(in) + "b";
    for (int j = 0; j < dof; ++j) {
      const std::string J = std::to_string(j);
      b += "    [[maybe_unused]] const lanes_d " + std::string(in) + "_" + J + " = lanes_d{";
      for (int l = 0; l < lanes; ++l) {
        b.append(l > 0 ? ", " : "").append(v).append("[");
        if (l > 0) b.append(std::to_string(l)).append(" * kN + ");
        b.append(J).append("]");
      }
      b += "};\n";
    }
  }
  std::vector<Output> lane_outs = tau_outs;
  for (std::size_t j = 0; j < lane_outs.size(); ++j) {
    lane_outs[j].lhs = "const lanes_d tau_" + std::to_string(j);
  }
  b += emit_lanes_body(g, lane_outs, "    ", "lanes_d", sincos_fn + "<lanes_d, lanes_u>");
  for (std::size_t j = 0; j < lane_outs.size(); ++j) {
    const std::string J = std::to_string(j);
    b.append("    for (std::size_t l = 0; l < kLanes; ++l) taub[l * kN + ").append(J);
    b.append("] = tau_").append(J).append("[l];\n");
  }
  b += "  }\n  return s;\n}\n\n";
  return b;
}

// The kernels of inverse_dynamics_batch (written before it) and its body: with GCC/Clang, four
// lanes (batch_lanes4: one AVX2 register in an x86-64-v3 variant, two SSE2 registers in the
// baseline one) and, where CHESSARM_GENERATED_V4 is defined (the clones are on), eight lanes in
// an x86-64-v4 (AVX-512) variant; the variant is chosen at run time by the CPU's features, the
// remainder goes state by state. The x86-64-v3 and -v4 kernels are compiled with GCC's
// pressure-aware scheduling before register allocation and its loop-pressure-aware register
// allocation (-fschedule-insns -fsched-pressure -fira-loop-pressure as a function attribute):
// it reorders the long straight-line body so fewer values wait in registers; with their
// Horner-form sin/cos (sincos_lanes) faster on four AVX2 and eight AVX-512 lanes
// (docs/arm_dynamics.md). On the SSE2 pairs of the baseline kernel the schedule is 1.7x
// slower, so that one keeps the default options and sincos_reduced. Explicit variants, not
// target_clones: clones cannot differ in their optimization options.
void batch_function(const Graph& g, const std::vector<Output>& tau_outs, int dof, bool fast_trig,
                    bool simd_clones, GeneratedFunction& f) {
  std::string b;
  b += "  const auto count = static_cast<std::size_t>(n < 0 ? 0 : n);\n";
  b += "  constexpr auto kN = static_cast<std::size_t>(kDof);\n";
  b += "  std::size_t s = 0;\n";
  if (fast_trig) {
    const std::string sig =
        "(std::size_t count, const double* q, const double* qd, const double* qdd, double* tau)";
    const std::string args = "(count, q, qd, qdd, tau)";
    f.prelude += "#if defined(__GNUC__)\n";
    if (simd_clones) {
      f.prelude += "#if defined(CHESSARM_GENERATED_V4)\n";
      const std::string opt =
          R"(optimize("schedule-insns", "sched-pressure", "ira-loop-pressure"))) )";
      f.prelude += batch_kernel(g, tau_outs, dof, 4,
                                "__attribute__((target(\"arch=x86-64-v3\"), " + opt,
                                "batch_lanes4_v3", "sincos_lanes");
      f.prelude += batch_kernel(g, tau_outs, dof, 8,
                                "__attribute__((target(\"arch=x86-64-v4\"), " + opt,
                                "batch_lanes8", "sincos_lanes");
      f.prelude += "#endif\n";
    }
    f.prelude += batch_kernel(g, tau_outs, dof, 4, "", "batch_lanes4_base", "sincos_reduced");
    // The four-lane kernel of this CPU (a function of its own: the benchmark times it alone).
    f.prelude += "std::size_t batch_lanes4" + sig + " noexcept {\n";
    if (simd_clones) {
      f.prelude += "#if defined(CHESSARM_GENERATED_V4)\n";
      f.prelude += "  static const bool v3 = __builtin_cpu_supports(\"x86-64-v3\");\n";
      f.prelude += "  if (v3) return batch_lanes4_v3" + args + ";\n";
      f.prelude += "#endif\n";
    }
    f.prelude += "  return batch_lanes4_base" + args + ";\n}\n";
    f.prelude += "#endif\n\n";
    b += "#if defined(__GNUC__)\n";
    if (simd_clones) {
      b += "#if defined(CHESSARM_GENERATED_V4)\n";
      b += "  static const bool v4 = __builtin_cpu_supports(\"avx512f\") && "
           "__builtin_cpu_supports(\"avx512dq\") &&\n"
           "                         __builtin_cpu_supports(\"avx512bw\") && "
           "__builtin_cpu_supports(\"avx512vl\");\n";
      b += "  if (v4) s = batch_lanes8(count, q, qd, qdd, tau);\n";
      b += "#endif\n";
    }
    b += "  s += batch_lanes4(count - s, q + s * kN, qd + s * kN, qdd + s * kN, tau + s * kN);\n";
    b += "#endif\n";
  }
  b += "  for (; s < count; ++s) inverse_dynamics(q + s * kN, qd + s * kN, qdd + s * kN, tau + s * "
       "kN);\n";
  f.body = b;
}

}  // namespace

GeneratedCode generate(const detail::DynParams& P, const GenerateOptions& options) {
  const std::string& ns = options.name_space;
  bool ok = !ns.empty() && (std::isalpha(static_cast<unsigned char>(ns[0])) || ns[0] == '_');
  for (char ch : ns) ok = ok && (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_');
  if (!ok) {
    throw std::invalid_argument("codegen: namespace '" + ns +
                                "': must be a C++ identifier ([A-Za-z_][A-Za-z0-9_]*)");
  }
  const int n = P.n;
  Graph g;
  ScopedGraph scope(g);
  const std::vector<Sym> q = inputs("q", n);
  const std::vector<Sym> qd = inputs("qd", n);
  const std::vector<Sym> qdd = inputs("qdd", n);
  const std::vector<Sym> wrench = inputs("wrench_E", 6);
  const std::vector<Sym> payload = inputs("payload_E", 10);
  const std::vector<Sym> zeros(static_cast<std::size_t>(n), Sym(0.0));
  const Sym grav[3] = {Sym(options.g_R.x()), Sym(options.g_R.y()), Sym(options.g_R.z())};
  const Sym nograv[3] = {Sym(0.0), Sym(0.0), Sym(0.0)};

  GeneratedCode code;
  code.options = options;
  code.dof = n;
  const std::string nn = std::to_string(n);
  {
    std::vector<Sym> tau(static_cast<std::size_t>(n));
    detail::rne<Sym>(P, q.data(), qd.data(), qdd.data(), grav, nullptr, tau.data());
    code.functions.push_back(make(
        g, "inverse_dynamics", "const double* q, const double* qd, const double* qdd, double* tau",
        {"q", "qd", "qdd"},
        "/// Inverse dynamics tau = M(q) qdd + c(q, qd) + g(q) with gravity kGravity [N m].\n"
        "/// q [rad], qd [rad/s], qdd [rad/s^2], tau: arrays of kDof entries.\n",
        outputs("tau", tau), options.fast_trig));
  }
  {
    std::vector<Sym> tau(static_cast<std::size_t>(n));
    detail::rne<Sym>(P, q.data(), qd.data(), qdd.data(), grav, wrench.data(), tau.data());
    code.functions.push_back(make(
        g, "inverse_dynamics_wrench",
        "const double* q, const double* qd, const double* qdd, const double* wrench_E, "
        "double* tau",
        {"q", "qd", "qdd", "wrench_E"},
        "/// Inverse dynamics with a tip wrench: tau = M qdd + c + g + J_b^T wrench_E [N m].\n"
        "/// wrench_E = (moment [N m], force [N]) the flange exerts on the environment, in the\n"
        "/// flange frame E about its origin (6 entries); other arrays as inverse_dynamics.\n",
        outputs("tau", tau), options.fast_trig));
  }
  {
    std::vector<Sym> tau(static_cast<std::size_t>(n));
    detail::rne<Sym>(P, q.data(), qd.data(), qdd.data(), grav, nullptr, tau.data(),
                     payload.data());
    code.functions.push_back(make(
        g, "inverse_dynamics_payload",
        "const double* q, const double* qd, const double* qdd, const double* payload_E, "
        "double* tau",
        {"q", "qd", "qdd", "payload_E"},
        "/// Inverse dynamics with a rigid payload fixed to the flange (gripper, carried object)\n"
        "/// [N m]. payload_E (10 entries, in the flange frame E): mass [kg], centre of mass\n"
        "/// (x, y, z) [m], inertia about the centre of mass Ixx, Iyy, Izz, Ixy, Ixz, Iyz\n"
        "/// [kg m^2]; a zero payload gives inverse_dynamics. Other arrays as inverse_dynamics.\n",
        outputs("tau", tau), options.fast_trig));
  }
  {
    std::vector<Sym> tau(static_cast<std::size_t>(n));
    detail::rne<Sym>(P, q.data(), zeros.data(), zeros.data(), grav, nullptr, tau.data());
    code.functions.push_back(make(g, "gravity_torques", "const double* q, double* tau", {"q"},
                                  "/// Gravity torques g(q) with gravity kGravity [N m].\n",
                                  outputs("tau", tau), options.fast_trig));
  }
  {
    std::vector<Sym> c(static_cast<std::size_t>(n));
    detail::rne<Sym>(P, q.data(), qd.data(), zeros.data(), nograv, nullptr, c.data());
    code.functions.push_back(make(g, "coriolis", "const double* q, const double* qd, double* c",
                                  {"q", "qd"},
                                  "/// Coriolis and centrifugal torques c(q, qd) = C(q, qd) qd "
                                  "[N m].\n",
                                  outputs("c", c), options.fast_trig));
  }
  {
    std::vector<Sym> M(static_cast<std::size_t>(n * n));
    detail::crba<Sym>(P, q.data(), M.data());
    code.functions.push_back(make(g, "mass_matrix", "const double* q, double* M", {"q"},
                                  "/// Joint-space mass matrix M(q), kDof x kDof, column-major "
                                  "(symmetric) [kg m^2].\n",
                                  outputs("M", M), options.fast_trig));
  }
  {
    std::array<detail::Tf<Sym>, detail::kDynMaxDof + 1> X;
    detail::link_frames<Sym>(P, q.data(), X.data());
    const auto& E = X[static_cast<std::size_t>(n)];
    std::vector<Output> outs;
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) {
        int id = g.zero();
        if (r < 3 && c < 3) id = E.R[static_cast<std::size_t>(r) * 3 + static_cast<std::size_t>(c)].id;
        if (r < 3 && c == 3) id = E.p[static_cast<std::size_t>(r)].id;
        if (r == 3 && c == 3) id = g.one();
        outs.push_back({"X_RE[" + std::to_string(c * 4 + r) + "]", id});
      }
    }
    code.functions.push_back(make(g, "fk", "const double* q, double* X_RE", {"q"},
                                  "/// Flange pose X_RE(q) (frame E in base R) as a 4x4 "
                                  "homogeneous matrix, column-major\n"
                                  "/// (Eigen::Map<Eigen::Matrix4d> compatible) [m].\n",
                                  outs, options.fast_trig));
  }

  {
    // d tau / dq and d tau / dqd of inverse_dynamics by forward-mode differentiation of its trace.
    std::vector<Sym> tau(static_cast<std::size_t>(n));
    detail::rne<Sym>(P, q.data(), qd.data(), qdd.data(), grav, nullptr, tau.data());
    std::vector<int> roots;
    roots.reserve(tau.size());
    for (const Sym& t : tau) roots.push_back(t.id);
    std::vector<Output> outs;
    for (int j = 0; j < n; ++j) {
      const std::vector<int> dq = g.derivative(roots, q[static_cast<std::size_t>(j)].id);
      for (int i = 0; i < n; ++i) {
        outs.push_back(
            {"dtau_dq[" + std::to_string(j * n + i) + "]", dq[static_cast<std::size_t>(i)]});
      }
    }
    for (int j = 0; j < n; ++j) {
      const std::vector<int> dv = g.derivative(roots, qd[static_cast<std::size_t>(j)].id);
      for (int i = 0; i < n; ++i) {
        outs.push_back(
            {"dtau_dqd[" + std::to_string(j * n + i) + "]", dv[static_cast<std::size_t>(i)]});
      }
    }
    code.functions.push_back(make(
        g, "inverse_dynamics_derivatives",
        "const double* q, const double* qd, const double* qdd, double* dtau_dq, double* dtau_dqd",
        {"q", "qd", "qdd"},
        "/// Partial derivatives of inverse_dynamics (gravity kGravity): dtau_dq = d tau / d q "
        "and\n"
        "/// dtau_dqd = d tau / d qd, kDof x kDof, column-major (column j: d tau / d q_j) [N m "
        "per\n"
        "/// joint unit, N m s per joint unit]. d tau / d qdd is M(q) (mass_matrix).\n",
        outs, options.fast_trig));
  }
  {
    std::vector<Sym> M(static_cast<std::size_t>(n * n));
    detail::crba<Sym>(P, q.data(), M.data());
    std::vector<Sym> h(static_cast<std::size_t>(n));
    detail::rne<Sym>(P, q.data(), qd.data(), zeros.data(), grav, nullptr, h.data());
    const std::vector<Sym> tau_in = inputs("tau", n);
    std::vector<Sym> rhs(static_cast<std::size_t>(n));
    for (std::size_t i = 0; i < rhs.size(); ++i) rhs[i] = tau_in[i] - h[i];
    code.functions.push_back(make(
        g, "forward_dynamics", "const double* q, const double* qd, const double* tau, double* qdd",
        {"q", "qd", "tau"},
        "/// Forward dynamics qdd = M(q)^-1 (tau - c(q, qd) - g(q)) with gravity kGravity, by an\n"
        "/// LDL^T factorisation of M without pivoting (M is positive definite) [rad/s^2].\n",
        outputs("qdd", ldlt_solve(n, M, rhs)), options.fast_trig));
  }
  {
    std::array<detail::Tf<Sym>, detail::kDynMaxDof + 1> X;
    detail::link_frames<Sym>(P, q.data(), X.data());
    const auto& E = X[static_cast<std::size_t>(n)];
    std::vector<int> roots;
    for (const Sym& r : E.R) roots.push_back(r.id);
    for (const Sym& p : E.p) roots.push_back(p.id);
    std::vector<Output> outs;
    for (int j = 0; j < n; ++j) {
      const std::vector<int> d = g.derivative(roots, q[static_cast<std::size_t>(j)].id);
      // omega = vee(dR R^T): (W21, W02, W10) with W = dR R^T (R row-major).
      const auto W = [&](int r, int c) {
        Sym acc(0.0);
        for (int k = 0; k < 3; ++k) {
          const auto rk = static_cast<std::size_t>(r) * 3 + static_cast<std::size_t>(k);
          const auto ck = static_cast<std::size_t>(c) * 3 + static_cast<std::size_t>(k);
          acc += Sym::from_id(d[rk]) * E.R[ck];
        }
        return acc.id;
      };
      const int col[6] = {W(2, 1), W(0, 2), W(1, 0), d[9], d[10], d[11]};
      for (int r = 0; r < 6; ++r) outs.push_back({"J[" + std::to_string(j * 6 + r) + "]", col[r]});
    }
    code.functions.push_back(make(
        g, "jacobian", "const double* q, double* J", {"q"},
        "/// Geometric Jacobian of the flange, 6 x kDof, column-major: rows 0-2 the angular\n"
        "/// velocity of E, rows 3-5 the velocity of E's origin, both in R, per joint velocity\n"
        "/// (omega = vee(dR/dq R^T), v = dp/dq of the traced fk).\n",
        outs, options.fast_trig));
  }
  {
    std::vector<Sym> tau(static_cast<std::size_t>(n));
    detail::rne<Sym>(P, q.data(), qd.data(), qdd.data(), grav, nullptr, tau.data());
    GeneratedFunction f;
    f.name = "inverse_dynamics_batch";
    f.declaration =
        "void inverse_dynamics_batch(int n, const double* q, const double* qd, "
        "const double* qdd, double* tau) noexcept";
    f.doc =
        "/// inverse_dynamics of n states in one call: state s is q[s * kDof + j] (likewise qd,\n"
        "/// qdd, tau). Blocks of states in SIMD lanes (8 with AVX-512, 4 with AVX2 or SSE2),\n"
        "/// the remainder one by one; each lane computes what inverse_dynamics computes\n"
        "/// (the cost below is per state).\n";
    f.ops = g.count([&] {
      std::vector<int> r;
      r.reserve(tau.size());
      for (const Sym& t : tau) r.push_back(t.id);
      return r;
    }());
    batch_function(g, outputs("tau", tau), n, options.fast_trig, options.simd_clones, f);
    f.no_clones = true;  // the dispatcher; its kernels carry the variants
    code.functions.push_back(f);
  }
  {
    // The trig every function here uses, callable on its own so tests can check it.
    GeneratedFunction f;
    f.name = "sincos";
    f.declaration = "void sincos(int n, const double* x, double* s, double* c) noexcept";
    f.doc =
        "/// s[i] = sin x[i], c[i] = cos x[i] for n angles, computed as every function of this\n"
        "/// file computes them (groups of four as in SIMD lanes, the rest one by one; |x| >= 1e5\n"
        "/// and NaN by std::sin and std::cos). The cost below is per angle.\n";
    f.ops.sin = 1;
    f.ops.cos = 1;
    f.body = "  const auto count = static_cast<std::size_t>(n < 0 ? 0 : n);\n";
    f.body += "  std::size_t i = 0;\n";
    if (options.fast_trig) {
      f.body += "  for (; i + 4 <= count; i += 4) batch_sincos<1>(x + i, s + i, c + i);\n";
      f.body += "  for (; i < count; ++i) fused_sincos(x[i], &s[i], &c[i]);\n";
    } else {
      f.body += "  for (; i < count; ++i) {\n";
      f.body += "    s[i] = std::sin(x[i]);\n    c[i] = std::cos(x[i]);\n  }\n";
    }
    code.functions.push_back(f);
  }

  std::string h;
  h += "#pragma once\n";
  h += "/// Generated by chessarm_codegen from " + options.source_description + ".\n";
  h += "/// Do not edit: the build writes this file (arm/codegen/, docs/arm_dynamics.md). The\n";
  h += "/// generator traces the recursive Newton-Euler, composite-rigid-body and link-frame\n";
  h += "/// recursions of chessarm::arm::Dynamics symbolically with the robot's constants folded\n";
  h += "/// in; the results agree with Dynamics for the same model to rounding (~1e-15 relative).\n";
  for (const auto& line : options.header_notes) h += "/// " + line + "\n";
  h += "///\n";
  h += "/// Frames and units: R robot base, E flange. Joint arrays have kDof entries in the model's\n";
  h += "/// joint convention: q [rad], qd [rad/s], qdd [rad/s^2], tau [N m]. Plain double arrays (no\n";
  h += "/// Eigen), no allocation, no exceptions, reentrant.";
  if (options.simd_clones) {
    h += " Built with GCC on x86-64, each\n";
    h += "/// function exists as a baseline and an x86-64-v3 (AVX2 + FMA) variant and the dynamic\n";
    h += "/// loader picks the one the CPU runs (an ifunc); results agree to rounding.\n";
  } else {
    h += "\n";
  }
  h += "///\n/// Example:\n///   double tau[kDof];\n///   chessarm::arm::generated::" + ns +
       "::inverse_dynamics(q, qd, qdd, tau);\n\n";
  h += "namespace chessarm::arm::generated::" + ns + " {\n\n";
  h += "/// Number of joints.\ninline constexpr int kDof = " + nn + ";\n";
  h += "/// Gravity compiled into inverse_dynamics and gravity_torques, in R [m/s^2].\n";
  h += "inline constexpr double kGravity[3] = {" + literal(options.g_R.x()) + ", " +
       literal(options.g_R.y()) + ", " + literal(options.g_R.z()) + "};\n\n";
  for (const auto& f : code.functions) {
    h += f.doc + "/// Cost: " + ops_text(f.ops) + ".\n" + f.declaration + ";\n\n";
  }
  h += "}  // namespace chessarm::arm::generated::" + ns + "\n";
  code.header = h;
  return code;
}

std::string GeneratedCode::source(const std::string& header_include) const {
  std::string s;
  s += "// Generated by chessarm_codegen from " + options.source_description +
       ". Do not edit.\n";
  s += "// Straight-line code traced from arm/src/dynamics_impl.hpp (docs/arm_dynamics.md).\n";
  s += "#include \"" + header_include +
       "\"\n\n#include <bit>\n#include <cmath>\n#include <cstddef>\n#include <cstdint>\n#include "
       "<cstring>\n\n";
  s += "namespace chessarm::arm::generated::" + options.name_space + " {\n\n";
  s += "static_assert(kDof == " + std::to_string(dof) +
       ", \"header and generated code disagree on the number of joints\");\n";
  for (int k = 0; k < 3; ++k) {
    s += "static_assert(kGravity[" + std::to_string(k) + "] == " +
         literal(options.g_R(k)) + ", \"header and generated code disagree on gravity\");\n";
  }
  s += "\n";
  std::string attr;
  if (options.simd_clones) {
    // Not under ThreadSanitizer: the ifunc resolver runs during relocation, before the TSan
    // runtime is up, and crashes (docs/static_analysis.md).
    s +=
        "// Runtime dispatch between baseline x86-64 and x86-64-v3 (AVX2 + FMA) code (GCC ifunc).\n"
        "#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && "
        "defined(__ELF__) && \\\n    !defined(CHESSARM_GENERATED_NO_CLONES) && "
        "!defined(__SANITIZE_THREAD__)\n"
        "#define CHESSARM_GENERATED_CLONES __attribute__((target_clones(\"arch=x86-64-v3\", "
        "\"default\")))\n"
        "#define CHESSARM_GENERATED_V4 1\n"
        "#else\n#define CHESSARM_GENERATED_CLONES\n#endif\n\n";
    attr = "CHESSARM_GENERATED_CLONES ";
  }
  if (options.fast_trig) {
    // The 4-lane vectors of inverse_dynamics_batch pass between inlined helpers of this file
    // only, so GCC's note that their by-value ABI differs without AVX does not apply.
    s += "#if defined(__GNUC__) && !defined(__clang__)\n#pragma GCC diagnostic ignored "
         "\"-Wpsabi\"\n#endif\n\n";
    s += kSincosHelper;
  }
  for (const auto& f : functions) {
    s += f.prelude;
    s += "// " + ops_text(f.ops) + "\n" + (f.no_clones ? "" : attr) + f.declaration + " {\n" +
         f.body + "}\n\n";
  }
  s += "}  // namespace chessarm::arm::generated::" + options.name_space + "\n";
  return s;
}

}  // namespace chessarm::arm::codegen
