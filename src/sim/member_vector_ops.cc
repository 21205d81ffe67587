#include "sim/member_vector_ops.h"

#include <algorithm>
#include <cmath>

#include <sundials/sundials_math.h>

#include "cleggtune/model/platform_rhs.h"

namespace cleggtune::sundials {
namespace {

// The vectors' data and length are read with the serial vector's macros
// (NV_DATA_S, NV_LENGTH_S), not its accessor functions: with 5 values per
// vector a call through the library's PLT for each was 8 % of a standalone
// run's instructions (callgrind).

// ---- the error norm ------------------------------------------------------------
// For a vector of S members of 5 values each: max_m sqrt(sum_{i<5} (x w)^2 / 5),
// the largest of the members' own weighted RMS norms (the serial vector's
// N_VWrmsNorm applied to each member; for S = 1 it is that norm bit for bit).
// sqrt and /5 are monotone and correctly rounded, so the maximum is taken
// over the sums and one square root suffices. A NaN anywhere is returned as
// NaN, as the serial norm would, so that the step fails instead of passing.
constexpr int kMember = kPlatformSize;

sunrealtype MaxMemberSum(sunindextype n, const double* x, const double* w, const double* mask) {
  double worst = 0.0;
  bool nan = false;
  for (sunindextype m = 0; m < n; m += kMember) {
    double sum = 0.0;
    for (int i = 0; i < kMember; ++i) {
      if (mask && !(mask[m + i] > 0.0)) continue;
      const double p = x[m + i] * w[m + i];
      sum += p * p;
    }
    nan = nan || std::isnan(sum);
    worst = std::max(worst, sum);
  }
  return nan ? std::nan("") : worst;
}

sunrealtype MemberMaxWrmsNorm(N_Vector x, N_Vector w) {
  const double sum = MaxMemberSum(NV_LENGTH_S(x), NV_DATA_S(x),
                                  NV_DATA_S(w), nullptr);
  return SUNRsqrt(sum / static_cast<sunrealtype>(kMember));
}

sunrealtype MemberMaxWrmsNormMask(N_Vector x, N_Vector w, N_Vector id) {
  const double sum = MaxMemberSum(NV_LENGTH_S(x), NV_DATA_S(x),
                                  NV_DATA_S(w), NV_DATA_S(id));
  return SUNRsqrt(sum / static_cast<sunrealtype>(kMember));
}

int MemberMaxWrmsNormVectorArray(int nvec, N_Vector* X, N_Vector* W, sunrealtype* nrm) {
  for (int i = 0; i < nvec; ++i) nrm[i] = MemberMaxWrmsNorm(X[i], W[i]);
  return 0;
}

int MemberMaxWrmsNormMaskVectorArray(int nvec, N_Vector* X, N_Vector* W, N_Vector id,
                                     sunrealtype* nrm) {
  for (int i = 0; i < nvec; ++i) nrm[i] = MemberMaxWrmsNormMask(X[i], W[i], id);
  return 0;
}

// The element-wise operations CVODE calls several times per step
// (copies, the error weights 1 / (rtol |y| + atol)). The serial versions are
// compiled for any target and cost ~8 instructions per element; these are
// the same arithmetic (so the same bits), in loops the compiler vectorises,
// including the serial N_VScale's and N_VLinearSum's special cases.
//
// ForEach(n, f) calls f(j) for j < n; for one member (n = 5, a standalone
// run) with the trip count known at compile time, so the loop is unrolled
// instead of a vector loop plus its scalar remainder for five values.
template <typename F>
inline void ForEach(sunindextype n, F&& f) {
  if (n == kMember) {
    for (int j = 0; j < kMember; ++j) f(j);
  } else {
    for (sunindextype j = 0; j < n; ++j) f(j);
  }
}

void BatchScale(sunrealtype c, N_Vector x, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(z);
  const double* xd = NV_DATA_S(x);
  double* zd = NV_DATA_S(z);
  if (c == 1.0) {
    if (xd != zd) std::copy(xd, xd + n, zd);
    return;
  }
  // c = -1 negates: -x and -1 * x are the same number.
  ForEach(n, [&](auto j) { zd[j] = c * xd[j]; });
}

void BatchAbs(N_Vector x, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(z);
  const double* xd = NV_DATA_S(x);
  double* zd = NV_DATA_S(z);
  ForEach(n, [&](auto j) { zd[j] = std::abs(xd[j]); });
}

void BatchInv(N_Vector x, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(z);
  const double* xd = NV_DATA_S(x);
  double* zd = NV_DATA_S(z);
  ForEach(n, [&](auto j) { zd[j] = 1.0 / xd[j]; });
}

void BatchAddConst(N_Vector x, sunrealtype b, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(z);
  const double* xd = NV_DATA_S(x);
  double* zd = NV_DATA_S(z);
  ForEach(n, [&](auto j) { zd[j] = xd[j] + b; });
}

// z = a x + b y with the serial version's cases: a = b gives a (x + y) and
// a = -b gives a (x - y), which round differently from a x + b y; a or b = 1
// and -1 are exact either way.
void BatchLinearSum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(z);
  const double* xd = NV_DATA_S(x);
  const double* yd = NV_DATA_S(y);
  double* zd = NV_DATA_S(z);
  const bool unit = a == 1.0 || a == -1.0 || b == 1.0 || b == -1.0;
  if (!unit && a == b) {
    ForEach(n, [&](auto j) { zd[j] = a * (xd[j] + yd[j]); });
  } else if (!unit && a == -b) {
    ForEach(n, [&](auto j) { zd[j] = a * (xd[j] - yd[j]); });
  } else {
    ForEach(n, [&](auto j) { zd[j] = a * xd[j] + b * yd[j]; });
  }
}

void BatchConst(sunrealtype c, N_Vector z) {
  double* zd = NV_DATA_S(z);
  std::fill(zd, zd + NV_LENGTH_S(z), c);
}

// CVODE's Nordsieck-array updates: Z_i = a_i x + Y_i and Z_i = c_i X_i.
int BatchScaleAddMulti(int nvec, sunrealtype* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  const sunindextype n = NV_LENGTH_S(x);
  const double* xd = NV_DATA_S(x);
  for (int i = 0; i < nvec; ++i) {
    const double ai = a[i];
    const double* yd = NV_DATA_S(Y[i]);
    double* zd = NV_DATA_S(Z[i]);
    ForEach(n, [&](auto j) { zd[j] = ai * xd[j] + yd[j]; });
  }
  return 0;
}

int BatchScaleVectorArray(int nvec, sunrealtype* c, N_Vector* X, N_Vector* Z) {
  for (int i = 0; i < nvec; ++i) BatchScale(c[i], X[i], Z[i]);
  return 0;
}

// z = sum_i c_i X_i, the stage and solution sums of the Runge-Kutta and
// multistep methods. SUNDIALS' serial version makes one pass over z per
// vector (a load and a store of z each time, c_i reloaded per element since
// z may alias it); with 5 S values this was half of the batch's instructions.
// Here one pass computes every element with the vectors in registers. The sum
// runs in the serial version's order (((c0 x0 + c1 x1) + c2 x2) + ...), so the
// result is the same bit for bit; one and two vectors go to N_VScale /
// N_VLinearSum, whose special cases round differently.
template <int kVectors>
void LinearCombinationFixed(sunindextype n, const sunrealtype* c, const double* const* x,
                            double* z) {
  sunrealtype cc[kVectors];
  const double* xx[kVectors];
  for (int i = 0; i < kVectors; ++i) {
    cc[i] = c[i];
    xx[i] = x[i];
  }
  ForEach(n, [&](auto j) {
    double acc = cc[0] * xx[0][j];
    for (int i = 1; i < kVectors; ++i) acc += cc[i] * xx[i][j];
    z[j] = acc;  // every x_i[j] is read before z[j] is written: z may be any X_i
  });
}

int BatchLinearCombination(int nvec, sunrealtype* c, N_Vector* X, N_Vector z) {
  if (nvec == 1) {
    BatchScale(c[0], X[0], z);
    return 0;
  }
  if (nvec == 2) {
    BatchLinearSum(c[0], X[0], c[1], X[1], z);
    return 0;
  }
  constexpr int kMax = 10;
  if (nvec < 1 || nvec > kMax) return N_VLinearCombination_Serial(nvec, c, X, z);
  const double* x[kMax];
  for (int i = 0; i < nvec; ++i) x[i] = NV_DATA_S(X[i]);
  const sunindextype n = NV_LENGTH_S(z);
  double* zd = NV_DATA_S(z);
  switch (nvec) {
    case 3: LinearCombinationFixed<3>(n, c, x, zd); break;
    case 4: LinearCombinationFixed<4>(n, c, x, zd); break;
    case 5: LinearCombinationFixed<5>(n, c, x, zd); break;
    case 6: LinearCombinationFixed<6>(n, c, x, zd); break;
    case 7: LinearCombinationFixed<7>(n, c, x, zd); break;
    case 8: LinearCombinationFixed<8>(n, c, x, zd); break;
    case 9: LinearCombinationFixed<9>(n, c, x, zd); break;
    default: LinearCombinationFixed<10>(n, c, x, zd); break;
  }
  return 0;
}

}  // namespace

void UseMemberVectorOps(N_Vector y) {
  N_Vector_Ops ops = y->ops;
  ops->nvwrmsnorm = MemberMaxWrmsNorm;
  ops->nvwrmsnormmask = MemberMaxWrmsNormMask;
  ops->nvwrmsnormvectorarray = MemberMaxWrmsNormVectorArray;
  ops->nvwrmsnormmaskvectorarray = MemberMaxWrmsNormMaskVectorArray;
  ops->nvlinearcombination = BatchLinearCombination;
  ops->nvscale = BatchScale;
  ops->nvabs = BatchAbs;
  ops->nvinv = BatchInv;
  ops->nvaddconst = BatchAddConst;
  ops->nvlinearsum = BatchLinearSum;
  ops->nvconst = BatchConst;
  ops->nvscaleaddmulti = BatchScaleAddMulti;
  ops->nvscalevectorarray = BatchScaleVectorArray;
}

}  // namespace cleggtune::sundials
