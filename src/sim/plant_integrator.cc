// The plant integrator: S platforms in lockstep (BatchedPlantIntegrator; a
// standalone run is a batch of one), a right-hand side over the model's
// equations (model/platform_rhs.h) handed to the SUNDIALS solver
// (sim/sundials_solver.h).
#include "sim/plant_integrator.h"

#include <algorithm>
#include <cmath>
#include <exception>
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

}  // namespace

struct BatchedPlantIntegrator::Impl {
  BatchRhsData data;
  std::vector<double> z;  // 5 S, member after member; the N_Vector's array
  Solver solver;
};

BatchedPlantIntegrator::BatchedPlantIntegrator(const ManipulatorParameters& shared,
                                               const std::vector<std::array<double, 6>>& B,
                                               const IntegratorOptions& options, double t0,
                                               const double* z0)
    : impl_(std::make_unique<Impl>()) {
  if (B.empty()) throw std::invalid_argument("a batch needs at least one member");
  Impl& m = *impl_;
  const std::size_t S = B.size();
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
  sundials::SetUp(m.solver, options, t0, m.z.data(), static_cast<sunindextype>(m.z.size()), BatchRhs,
        &m.data, &m.data.error, BatchJacobian);
  m.solver.rhs_error = &m.data.rhs_error;
}

BatchedPlantIntegrator::~BatchedPlantIntegrator() = default;

int BatchedPlantIntegrator::size() const { return impl_->data.size; }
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

bool BatchedPlantIntegrator::Advance(double t0, double t1, std::string* error) {
  Impl& m = *impl_;
  // One cos and sin of psi per member and interval; the right-hand side
  // evaluations inside the interval start from them.
  for (int i = 0; i < m.data.size; ++i) {
    MemberRhs& p = m.data.members[static_cast<std::size_t>(i)];
    if (!p.active) continue;
    p.psi0 = m.z[static_cast<std::size_t>(kMemberSize * i + 2)];
    p.cos0 = std::cos(p.psi0);
    p.sin0 = std::sin(p.psi0);
  }
  return sundials::Advance(impl_->solver, t0, t1, error);
}

IntegratorStats BatchedPlantIntegrator::stats() const { return impl_->solver.total; }

}  // namespace cleggtune
