// The plant integrator: S platforms in lockstep (BatchedPlantIntegrator; a
// standalone run is a batch of one), a right-hand side over the model's
// equations (model/platform_rhs.h), integrated by the in-house Dormand-Prince
// 5(4) stepper with per-member steps (`erk`) or handed to the SUNDIALS
// solver (sim/sundials_solver.h: CVODE `adams` and `bdf`).
#include "sim/plant_integrator.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <sstream>
#include <stdexcept>

#include "cleggtune/model/platform_rhs.h"
#include "sim/block_linear_solver.h"
#include "sim/sundials_solver.h"

namespace cleggtune {
namespace {

constexpr int kMember = kPlatformSize;
using sundials::Solver;

// What the right-hand side needs of one member, contiguous.
struct MemberRhs {
  PlatformCoefficients platform;  // its B (eq. 9) and the inner loop's N
  double U[2] = {0, 0};           // held [u_c, omega_c]
  // psi at the interval's start and its cosine and sine (see BatchDerivative).
  double psi0 = 0.0, cos0 = 1.0, sin0 = 0.0;
  bool active = true;  // false: zero derivative
};

struct BatchRhsData {
  int size = 0;
  PlatformMode mode = PlatformMode::kDynamic;  // shared by every member
  std::vector<MemberRhs> members;
  std::string error;      // SUNDIALS' messages
  std::string rhs_error;  // the right-hand side's, e.g. which member is not finite
};

// cos and sin of psi = psi0 + d from those of psi0 by the angle-addition
// formulas, with cos d and sin d by their Taylor series to d^10 and d^9: for
// |d| <= kSmallAngle the truncation error is below 1e-22, and the result is
// within 2.2e-16 of the exact value (libm: 5.6e-17; measured over 1e7 random
// angles) for a quarter of libm's instructions. Within one sample interval
// psi moves by |omega| Ts (< 0.01 rad here); beyond kSmallAngle libm is
// called. This is the one place where a member's arithmetic differs from the
// standalone run's (by rounding); with libm's cos and sin the right-hand
// side was a third of a 16-member batch's instructions.
constexpr double kSmallAngle = 0.05;

inline void CosSinNear(double psi, const MemberRhs& mr, double* c, double* s) {
  const double d = psi - mr.psi0;
  if (std::abs(d) <= kSmallAngle) [[likely]] {
    constexpr double s3 = -1.0 / 6, s5 = 1.0 / 120, s7 = -1.0 / 5040, s9 = 1.0 / 362880;
    constexpr double c2 = -0.5, c4 = 1.0 / 24, c6 = -1.0 / 720, c8 = 1.0 / 40320,
                     c10 = -1.0 / 3628800;
    const double d2 = d * d;
    const double sd = d + d * d2 * (s3 + d2 * (s5 + d2 * (s7 + d2 * s9)));
    const double cd = 1.0 + d2 * (c2 + d2 * (c4 + d2 * (c6 + d2 * (c8 + d2 * c10))));
    *c = mr.cos0 * cd - mr.sin0 * sd;
    *s = mr.sin0 * cd + mr.cos0 * sd;
  } else {
    *c = std::cos(psi);
    *s = std::sin(psi);
  }
}

// d/dt [x, y, psi, u, omega] of every member: the model's PlatformRhs
// (model/platform_rhs.h), with cos psi and sin psi as above. Returns the
// first active member with a non-finite state, or -1.
template <PlatformMode kMode>
int BatchDerivative(const BatchRhsData& d, const double* __restrict z, double* __restrict dz) {
  int bad = -1;
  const MemberRhs* mr = d.members.data();
  const int S = d.size;
  for (int m = 0; m < S; ++m) {
    const double* zm = z + kMember * m;
    double* dm = dz + kMember * m;
    const MemberRhs& p = mr[m];
    // z - z is 0 for a finite z, NaN otherwise.
    const double probe = (zm[0] - zm[0]) + (zm[1] - zm[1]) + (zm[2] - zm[2]) +
                         (zm[3] - zm[3]) + (zm[4] - zm[4]);
    if (!p.active || !(probe == 0.0)) [[unlikely]] {
      if (p.active && bad < 0) bad = m;
      for (int i = 0; i < kMember; ++i) dm[i] = 0.0;
      continue;
    }
    double c, s;
    CosSinNear(zm[2], p, &c, &s);
    PlatformRhs<kMode>(p.platform, zm, p.U[0], p.U[1], c, s, dm);
  }
  return bad;
}

int BatchRhs(sunrealtype /*t*/, N_Vector y, N_Vector ydot, void* user_data) {
  auto* data = static_cast<BatchRhsData*>(user_data);
  try {
    const double* z = NV_DATA_S(y);
    double* dz = NV_DATA_S(ydot);
    int bad = -1;
    switch (data->mode) {
      case PlatformMode::kDynamic:
        bad = BatchDerivative<PlatformMode::kDynamic>(*data, z, dz);
        break;
      case PlatformMode::kKinematic:
        bad = BatchDerivative<PlatformMode::kKinematic>(*data, z, dz);
        break;
      case PlatformMode::kCompensated:
        bad = BatchDerivative<PlatformMode::kCompensated>(*data, z, dz);
        break;
    }
    if (bad >= 0) {
      // A batch of one is a standalone run: no member to name.
      data->rhs_error = data->size == 1 ? std::string("non-finite plant state")
                                        : "non-finite plant state of member " + std::to_string(bad);
      return -1;
    }
    return 0;
  } catch (const std::exception& e) {
    data->rhs_error = e.what();
    return -1;
  } catch (...) {
    data->rhs_error = "unknown exception in the right-hand side";
    return -1;
  }
}

// The BDF Jacobian, one PlatformJacobian block per member (zero for an
// inactive member, whose derivative is zero).
int BatchJacobian(sunrealtype /*t*/, N_Vector y, N_Vector /*fy*/, SUNMatrix J, void* user_data,
                  N_Vector, N_Vector, N_Vector) {
  const auto* data = static_cast<const BatchRhsData*>(user_data);
  const double* z = NV_DATA_S(y);

  for (int m = 0; m < data->size; ++m) {
    const MemberRhs& p = data->members[static_cast<std::size_t>(m)];
    double* block = sundials::MatrixBlock(J, m);
    if (!p.active) {
      std::fill(block, block + 25, 0.0);
      continue;
    }
    PlatformJacobian(p.platform, z + kMember * m, p.U[0], p.U[1], block);
  }
  return 0;
}



// ---------------------------------------------------------------------------
// `erk`: an embedded Dormand-Prince 5(4) pair (Dormand & Prince 1980; the
// DOPRI5 tableau of Hairer, Norsett & Wanner, Solving ODEs I, II.5), FSAL,
// propagating the 5th-order solution with the 4th-order embedded error
// estimate, and a step size of EACH member's own: its error norm, accept /
// reject decisions, PI controller and carried step are computed from its own
// 5 values only, so a member's trajectory is a function of its own state,
// input and options, bit for bit, whatever its batch-mates (and whether it
// has any). The stages of all stepping members are computed one stage at a
// time over the batch's contiguous arrays.

// The DOPRI5 tableau.
constexpr double kC2 = 1.0 / 5, kC3 = 3.0 / 10, kC4 = 4.0 / 5, kC5 = 8.0 / 9;
constexpr double kA21 = 1.0 / 5;
constexpr double kA31 = 3.0 / 40, kA32 = 9.0 / 40;
constexpr double kA41 = 44.0 / 45, kA42 = -56.0 / 15, kA43 = 32.0 / 9;
constexpr double kA51 = 19372.0 / 6561, kA52 = -25360.0 / 2187, kA53 = 64448.0 / 6561,
                 kA54 = -212.0 / 729;
constexpr double kA61 = 9017.0 / 3168, kA62 = -355.0 / 33, kA63 = 46732.0 / 5247,
                 kA64 = 49.0 / 176, kA65 = -5103.0 / 18656;
constexpr double kA71 = 35.0 / 384, kA73 = 500.0 / 1113, kA74 = 125.0 / 192,
                 kA75 = -2187.0 / 6784, kA76 = 11.0 / 84;
// 5th-order minus 4th-order weights (the error estimate's).
constexpr double kE1 = 71.0 / 57600, kE3 = -71.0 / 16695, kE4 = 71.0 / 1920,
                 kE5 = -17253.0 / 339200, kE6 = 22.0 / 525, kE7 = -1.0 / 40;
// Hairer's step-size controller (DOPRI5's defaults): h_new = h / fac with
// fac = err^(1/5 - 0.75 beta) / err_prev^beta / safety, bounded to
// [1 / facmax, 1 / facmin].
constexpr double kSafety = 0.9, kFacMin = 0.2, kFacMax = 10.0, kBeta = 0.04;
constexpr double kExpo1 = 0.2 - kBeta * 0.75;
constexpr double kUround = 2.220446049250313e-16;
constexpr const char* kNonFinite = "non-finite plant state";

// What the DOPRI stepper keeps of one member between steps and intervals.
struct MemberStepper {
  double t = 0.0, b = 0.0;  // where it is and where its current span ends
  double h = 0.0;           // the step to try next
  double facold = 1e-4;     // the PI controller's previous accepted error
  long attempts = 0;        // steps tried in the current span
  bool has_step = false;    // false until its first span: Hairer's initial step
  bool reject = false;      // the previous attempt was rejected
  bool failed = false;
  IntegratorStats stats;
  std::string failure;      // why it failed (its own words: no member index)
};

// One member's derivative; false (and a zero derivative) when its state is
// not finite.
template <PlatformMode kMode>
inline bool MemberDerivative(const MemberRhs& p, const double* __restrict z, double* __restrict dz) {
  // z - z is 0 for a finite z, NaN otherwise.
  const double probe = (z[0] - z[0]) + (z[1] - z[1]) + (z[2] - z[2]) + (z[3] - z[3]) + (z[4] - z[4]);
  if (!(probe == 0.0)) [[unlikely]] {
    for (int i = 0; i < kMember; ++i) dz[i] = 0.0;
    return false;
  }
  double c, s;
  CosSinNear(z[2], p, &c, &s);
  PlatformRhs<kMode>(p.platform, z, p.U[0], p.U[1], c, s, dz);
  return true;
}

struct Dopri {
  std::vector<MemberStepper> members;
  std::vector<double> k[7];     // the stages, 5 S each, member after member
  std::vector<double> y_stage;  // a stage's argument
  std::vector<double> y_new;    // the step's 5th-order solution
  std::vector<int> stepping;    // the members still stepping in this span
};

// Hairer's initial step (DOPRI5's hinit) for one member at z with f0 = f(z),
// at most hmax; one more derivative evaluation (counted). Returns 0 when that
// evaluation met a non-finite state.
template <PlatformMode kMode>
double InitialStep(const MemberRhs& p, const IntegratorOptions& o, const double* z, const double* f0,
                   double hmax, MemberStepper* ms) {
  double sk[kMember];
  double dnf = 0.0, dny = 0.0;
  for (int i = 0; i < kMember; ++i) {
    sk[i] = o.atol + o.rtol * std::abs(z[i]);
    dnf += (f0[i] / sk[i]) * (f0[i] / sk[i]);
    dny += (z[i] / sk[i]) * (z[i] / sk[i]);
  }
  double h = (dnf <= 1e-10 || dny <= 1e-10) ? 1e-6 : std::sqrt(dny / dnf) * 0.01;
  h = std::min(h, hmax);
  double y1[kMember], f1[kMember];
  for (int i = 0; i < kMember; ++i) y1[i] = z[i] + h * f0[i];
  ++ms->stats.rhs_evals;
  if (!MemberDerivative<kMode>(p, y1, f1)) return 0.0;
  double der2 = 0.0;
  for (int i = 0; i < kMember; ++i) der2 += ((f1[i] - f0[i]) / sk[i]) * ((f1[i] - f0[i]) / sk[i]);
  der2 = std::sqrt(der2) / h;
  const double der12 = std::max(std::abs(der2), std::sqrt(dnf));
  const double h1 = der12 <= 1e-15 ? std::max(1e-6, h * 1e-3) : std::pow(0.01 / der12, 1.0 / 5.0);
  return std::min({100.0 * h, h1, hmax});
}

// Steps every active member with a non-empty span over it. Returns false
// when a member failed (its MemberStepper says why); the others are not
// affected.
template <PlatformMode kMode>
bool DopriAdvance(const BatchRhsData& d, const IntegratorOptions& o, const std::vector<double>& span_a,
                  const std::vector<double>& span_b, double* z, Dopri* dp) {
  const int S = d.size;
  std::vector<int>& list = dp->stepping;
  list.clear();
  bool all_ok = true;
  auto fail = [&](int m, std::string why) {
    MemberStepper& ms = dp->members[static_cast<std::size_t>(m)];
    if (!ms.failed) {
      ms.failed = true;
      ms.failure = std::move(why);
    }
    all_ok = false;
  };
  auto at = [](double t) {
    std::ostringstream os;
    os << " at t = " << t;
    return os.str();
  };
  // Start each member's span: k1 = f(z) under its new input (the input
  // jumps at every sample: FSAL cannot carry k7 across), its first step.
  for (int m = 0; m < S; ++m) {
    const auto mu = static_cast<std::size_t>(m);
    MemberStepper& ms = dp->members[mu];
    ms.failed = false;
    ms.failure.clear();
    const MemberRhs& p = d.members[mu];
    if (!p.active || !(span_b[mu] > span_a[mu])) continue;
    ms.t = span_a[mu];
    ms.b = span_b[mu];
    ms.attempts = 0;
    double* zm = z + kMember * m;
    double* k1 = dp->k[0].data() + kMember * m;
    ++ms.stats.rhs_evals;
    if (!MemberDerivative<kMode>(p, zm, k1)) {
      fail(m, std::string(kNonFinite) + at(ms.t));
      continue;
    }
    const double span = ms.b - ms.t;
    if (!ms.has_step) {
      ms.h = InitialStep<kMode>(p, o, zm, k1, span, &ms);
      if (!(ms.h > 0.0)) {
        fail(m, std::string(kNonFinite) + at(ms.t));
        continue;
      }
      ms.has_step = true;
      ms.facold = 1e-4;
    }
    ms.h = std::min(ms.h, span);
    ms.reject = false;
    list.push_back(m);
  }

  const double* k1 = dp->k[0].data();
  double* k2 = dp->k[1].data();
  double* k3 = dp->k[2].data();
  double* k4 = dp->k[3].data();
  double* k5 = dp->k[4].data();
  double* k6 = dp->k[5].data();
  double* k7 = dp->k[6].data();
  double* ys = dp->y_stage.data();
  double* yn = dp->y_new.data();
  // One pass per stage over the stepping members.
  auto stage = [&](double* k_out, auto&& combine) {
    for (int m : list) {
      MemberStepper& ms = dp->members[static_cast<std::size_t>(m)];
      if (ms.failed) continue;
      const int o5 = kMember * m;
      const double h = ms.h;
      for (int i = o5; i < o5 + kMember; ++i) ys[i] = combine(i, h);
      ++ms.stats.rhs_evals;
      if (!MemberDerivative<kMode>(d.members[static_cast<std::size_t>(m)], ys + o5, k_out + o5)) {
        fail(m, std::string(kNonFinite) + at(ms.t));
      }
    }
  };
  while (!list.empty()) {
    // The last step of a span is stretched or shortened to land on b exactly.
    for (int m : list) {
      MemberStepper& ms = dp->members[static_cast<std::size_t>(m)];
      if (ms.t + 1.01 * ms.h >= ms.b) ms.h = ms.b - ms.t;
    }
    stage(k2, [&](int i, double h) { return z[i] + h * (kA21 * k1[i]); });
    stage(k3, [&](int i, double h) { return z[i] + h * (kA31 * k1[i] + kA32 * k2[i]); });
    stage(k4, [&](int i, double h) { return z[i] + h * (kA41 * k1[i] + kA42 * k2[i] + kA43 * k3[i]); });
    stage(k5, [&](int i, double h) {
      return z[i] + h * (kA51 * k1[i] + kA52 * k2[i] + kA53 * k3[i] + kA54 * k4[i]);
    });
    stage(k6, [&](int i, double h) {
      return z[i] + h * (kA61 * k1[i] + kA62 * k2[i] + kA63 * k3[i] + kA64 * k4[i] + kA65 * k5[i]);
    });
    // The 5th-order solution and its derivative (the next step's k1: FSAL).
    for (int m : list) {
      MemberStepper& ms = dp->members[static_cast<std::size_t>(m)];
      if (ms.failed) continue;
      const int o5 = kMember * m;
      const double h = ms.h;
      for (int i = o5; i < o5 + kMember; ++i) {
        yn[i] = z[i] + h * (kA71 * k1[i] + kA73 * k3[i] + kA74 * k4[i] + kA75 * k5[i] + kA76 * k6[i]);
      }
      ++ms.stats.rhs_evals;
      if (!MemberDerivative<kMode>(d.members[static_cast<std::size_t>(m)], yn + o5, k7 + o5)) {
        fail(m, std::string(kNonFinite) + at(ms.t));
      }
    }
    // Each member's error test, step-size control and acceptance.
    std::size_t kept = 0;
    for (int m : list) {
      MemberStepper& ms = dp->members[static_cast<std::size_t>(m)];
      if (ms.failed) continue;
      const int o5 = kMember * m;
      const double h = ms.h;
      double sum = 0.0;
      for (int i = o5; i < o5 + kMember; ++i) {
        const double e = h * (kE1 * k1[i] + kE3 * k3[i] + kE4 * k4[i] + kE5 * k5[i] + kE6 * k6[i] + kE7 * k7[i]);
        const double sk = o.atol + o.rtol * std::max(std::abs(z[i]), std::abs(yn[i]));
        sum += (e / sk) * (e / sk);
      }
      const double err = std::sqrt(sum / kMember);
      ++ms.attempts;
      if (!std::isfinite(err)) {
        fail(m, std::string(kNonFinite) + at(ms.t));
        continue;
      }
      const double fac11 = std::pow(err, kExpo1);
      if (err <= 1.0) {
        // Accepted: the PI controller (Lund stabilisation) proposes the next step.
        double fac = fac11 / std::pow(ms.facold, kBeta);
        fac = std::max(1.0 / kFacMax, std::min(1.0 / kFacMin, fac / kSafety));
        double h_new = h / fac;
        ms.facold = std::max(err, 1e-4);
        if (ms.reject) h_new = std::min(h_new, h);
        ms.reject = false;
        ++ms.stats.steps;
        const bool last = h == ms.b - ms.t;
        ms.t = last ? ms.b : ms.t + h;
        std::copy(yn + o5, yn + o5 + kMember, z + o5);
        std::copy(k7 + o5, k7 + o5 + kMember, dp->k[0].data() + o5);
        // The proposal, not the step shortened to land on b: the next span's first guess.
        ms.h = h_new;
        if (last) continue;  // done with this span
      } else {
        ++ms.stats.error_test_failures;
        ms.h = h / std::min(1.0 / kFacMin, fac11 / kSafety);
        ms.reject = true;
      }
      if (ms.attempts >= o.max_steps) {
        std::ostringstream os;
        os << "mxstep = " << o.max_steps << " steps taken before reaching t = " << ms.b
           << " (max_steps per sample interval)" << at(ms.t);
        fail(m, os.str());
        continue;
      }
      if (0.1 * std::abs(ms.h) <= std::abs(ms.t) * kUround) {
        std::ostringstream os;
        os << "step size " << ms.h << " too small" << at(ms.t);
        fail(m, os.str());
        continue;
      }
      list[kept++] = m;
    }
    list.resize(kept);
  }
  return all_ok;
}

}  // namespace

struct BatchedPlantIntegrator::Impl {
  BatchRhsData data;
  IntegratorOptions options;
  std::vector<double> z;  // 5 S, member after member; the N_Vector's array
  std::vector<double> span_a, span_b;  // each member's next span
  // `erk`: the in-house DOPRI stepper; otherwise SUNDIALS' CVODE.
  std::unique_ptr<Dopri> dopri;
  Solver solver;
  std::string failure;  // a shared-step (CVODE) failure, for every member
};

BatchedPlantIntegrator::BatchedPlantIntegrator(const ManipulatorParameters& shared,
                                               const std::vector<std::array<double, 6>>& B,
                                               const IntegratorOptions& options, double t0,
                                               const double* z0)
    : impl_(std::make_unique<Impl>()) {
  if (B.empty()) throw std::invalid_argument("a batch needs at least one member");
  Impl& m = *impl_;
  const std::size_t S = B.size();
  m.options = options;
  m.data.size = static_cast<int>(S);
  m.data.mode = shared.platform;
  m.data.members.resize(S);
  for (std::size_t i = 0; i < S; ++i) {
    ManipulatorParameters p = shared;
    p.B = B[i];
    std::string why;
    if (!p.IsValid(&why)) {
      throw std::invalid_argument("batch member " + std::to_string(i) + ": invalid plant: " + why);
    }
    m.data.members[i].platform = PlatformCoefficients::Of(p);
  }
  m.z.assign(z0, z0 + kMemberSize * S);
  m.span_a.assign(S, t0);
  m.span_b.assign(S, t0);
  if (options.method == IntegratorMethod::kErk) {
    std::string why;
    if (!options.IsValid(&why)) throw std::invalid_argument("integrator options: " + why);
    m.dopri = std::make_unique<Dopri>();
    m.dopri->members.resize(S);
    for (std::vector<double>& k : m.dopri->k) k.assign(kMemberSize * S, 0.0);
    m.dopri->y_stage.assign(kMemberSize * S, 0.0);
    m.dopri->y_new.assign(kMemberSize * S, 0.0);
    m.dopri->stepping.reserve(S);
    return;
  }
  sundials::SetUp(m.solver, options, t0, m.z.data(), static_cast<sunindextype>(m.z.size()), BatchRhs,
        &m.data, &m.data.error, BatchJacobian);
  m.solver.rhs_error = &m.data.rhs_error;
}

BatchedPlantIntegrator::~BatchedPlantIntegrator() = default;

int BatchedPlantIntegrator::size() const { return impl_->data.size; }
bool BatchedPlantIntegrator::per_member_steps() const { return impl_->dopri != nullptr; }
double* BatchedPlantIntegrator::state() { return impl_->z.data(); }
const double* BatchedPlantIntegrator::state() const { return impl_->z.data(); }

void BatchedPlantIntegrator::SetInput(int member, const Input& U) {
  MemberRhs& p = impl_->data.members[static_cast<std::size_t>(member)];
  p.U[0] = U[0];
  p.U[1] = U[1];
}

void BatchedPlantIntegrator::SetActive(int member, bool active) {
  Impl& m = *impl_;
  m.data.members[static_cast<std::size_t>(member)].active = active;
  if (!active) {
    double* zm = m.z.data() + kMemberSize * member;
    bool finite = true;
    for (int i = 0; i < kMemberSize; ++i) finite = finite && std::isfinite(zm[i]);
    if (!finite) std::fill(zm, zm + kMemberSize, 0.0);
  }
}

bool BatchedPlantIntegrator::active(int member) const {
  return impl_->data.members[static_cast<std::size_t>(member)].active;
}

void BatchedPlantIntegrator::SetSpan(int member, double a, double b) {
  impl_->span_a[static_cast<std::size_t>(member)] = a;
  impl_->span_b[static_cast<std::size_t>(member)] = b;
}

bool BatchedPlantIntegrator::Advance(double t0, double t1, std::string* error) {
  std::fill(impl_->span_a.begin(), impl_->span_a.end(), t0);
  std::fill(impl_->span_b.begin(), impl_->span_b.end(), t1);
  return AdvanceSpans(error);
}

bool BatchedPlantIntegrator::AdvanceSpans(std::string* error) {
  Impl& m = *impl_;
  // One cos and sin of psi per member and span; the right-hand side
  // evaluations inside the span start from them.
  const int S = m.data.size;
  double t0 = 0.0, t1 = 0.0;
  bool any = false;
  for (int i = 0; i < S; ++i) {
    const auto iu = static_cast<std::size_t>(i);
    MemberRhs& p = m.data.members[iu];
    if (!p.active || !(m.span_b[iu] > m.span_a[iu])) continue;
    if (!m.dopri) {
      if (any && (m.span_a[iu] != t0 || m.span_b[iu] != t1)) {
        throw std::logic_error("shared-step integrator: every member's span must be the same");
      }
      t0 = m.span_a[iu];
      t1 = m.span_b[iu];
    }
    any = true;
    p.psi0 = m.z[static_cast<std::size_t>(kMemberSize * i + 2)];
    p.cos0 = std::cos(p.psi0);
    p.sin0 = std::sin(p.psi0);
  }
  if (m.dopri) {
    bool ok = true;
    switch (m.data.mode) {
      case PlatformMode::kDynamic:
        ok = DopriAdvance<PlatformMode::kDynamic>(m.data, m.options, m.span_a, m.span_b, m.z.data(), m.dopri.get());
        break;
      case PlatformMode::kKinematic:
        ok = DopriAdvance<PlatformMode::kKinematic>(m.data, m.options, m.span_a, m.span_b, m.z.data(), m.dopri.get());
        break;
      case PlatformMode::kCompensated:
        ok = DopriAdvance<PlatformMode::kCompensated>(m.data, m.options, m.span_a, m.span_b, m.z.data(),
                                                      m.dopri.get());
        break;
    }
    if (!ok && error) {
      // The first member that failed; a batch of one is a standalone run: no member to name.
      for (int i = 0; i < S; ++i) {
        const MemberStepper& ms = m.dopri->members[static_cast<std::size_t>(i)];
        if (!ms.failed) continue;
        *error = "erk step failed: " + ms.failure;
        if (S > 1) {
          const std::size_t at = error->find(kNonFinite);
          if (at != std::string::npos) error->insert(at + std::string(kNonFinite).size(), " of member " + std::to_string(i));
          else *error += " (member " + std::to_string(i) + ")";
        }
        break;
      }
    }
    return ok;
  }
  m.failure.clear();
  if (!any) return true;
  if (sundials::Advance(m.solver, t0, t1, error)) return true;
  if (error) m.failure = *error;
  return false;
}

bool BatchedPlantIntegrator::failed(int member) const {
  if (!impl_->dopri) return !impl_->failure.empty();
  return impl_->dopri->members[static_cast<std::size_t>(member)].failed;
}

std::string BatchedPlantIntegrator::failure(int member) const {
  if (!impl_->dopri) return impl_->failure;
  const MemberStepper& ms = impl_->dopri->members[static_cast<std::size_t>(member)];
  return ms.failed ? "erk step failed: " + ms.failure : std::string();
}

IntegratorStats BatchedPlantIntegrator::stats() const {
  if (!impl_->dopri) return impl_->solver.total;
  IntegratorStats total;
  for (const MemberStepper& ms : impl_->dopri->members) {
    total.steps += ms.stats.steps;
    total.rhs_evals += ms.stats.rhs_evals;
    total.error_test_failures += ms.stats.error_test_failures;
  }
  return total;
}

IntegratorStats BatchedPlantIntegrator::stats(int member) const {
  if (!impl_->dopri) return impl_->solver.total;
  return impl_->dopri->members[static_cast<std::size_t>(member)].stats;
}

}  // namespace cleggtune
