// SUNDIALS wrapper: CVODE (Adams with a fixed-point corrector, or BDF with
// Newton + a direct solver) and ARKODE ERKStep (Dormand-Prince 5(4)), for one
// platform or for S platforms in lockstep. Every SUNDIALS return flag is
// checked and reported with the call's name.
#include "sim/plant_integrator.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <sstream>
#include <stdexcept>

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_math.h>
#include <sundials/sundials_types.h>
#include <sundials/sundials_version.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

namespace cleggtune {
namespace {

static_assert(sizeof(sunrealtype) == sizeof(double), "cleggtune needs SUNDIALS built with double");

struct RhsData {
  const MobileManipulator* model = nullptr;
  Input U = Input::Zero();
  std::string error;  // last SUNDIALS or callback message
};

// y' = f(t, y) for the platform states under the held input. C callback:
// never lets an exception escape; a non-finite state is an unrecoverable
// failure so the run is reported as diverged instead of looping.
int PlatformRhs(sunrealtype /*t*/, N_Vector y, N_Vector ydot, void* user_data) {
  auto* data = static_cast<RhsData*>(user_data);
  try {
    const double* z = N_VGetArrayPointer(y);
    double* dz = N_VGetArrayPointer(ydot);
    for (int i = 0; i < PlantIntegrator::kSize; ++i) {
      if (!std::isfinite(z[i])) {
        data->error = "non-finite plant state";
        return -1;
      }
    }
    const Eigen::Matrix<double, 5, 1> d = data->model->PlatformDerivative(z, data->U);
    for (int i = 0; i < PlantIntegrator::kSize; ++i) dz[i] = d[i];
    return 0;
  } catch (const std::exception& e) {
    data->error = e.what();
    return -1;
  } catch (...) {
    data->error = "unknown exception in the right-hand side";
    return -1;
  }
}

#if SUNDIALS_VERSION_MAJOR < 7
// SUNDIALS 6 prints errors to stderr by default; the library never prints,
// so capture the message (user_data: the std::string to write) for the run's
// status instead.
void CaptureError(int /*code*/, const char* module, const char* function, char* msg,
                  void* user_data) {
  auto* error = static_cast<std::string*>(user_data);
  *error = std::string(module ? module : "") + "::" + (function ? function : "") + ": " +
           (msg ? msg : "");
}
#endif

void Check(int flag, const char* call) {
  if (flag < 0) {
    std::ostringstream os;
    os << call << " failed with flag " << flag;
    throw std::runtime_error(os.str());
  }
}

template <typename T>
T* CheckPtr(T* p, const char* call) {
  if (!p) throw std::runtime_error(std::string(call) + " returned NULL");
  return p;
}

struct ContextDeleter {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct VectorDeleter {
  void operator()(_generic_N_Vector* v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(_generic_SUNMatrix* m) const { SUNMatDestroy(m); }
};
struct LinSolDeleter {
  void operator()(_generic_SUNLinearSolver* s) const { SUNLinSolFree(s); }
};
struct NonlinSolDeleter {
  void operator()(_generic_SUNNonlinearSolver* s) const { SUNNonlinSolFree(s); }
};
struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};
struct ErkDeleter {
  void operator()(void* mem) const { ERKStepFree(&mem); }
};

// ---- the batch's error norm ---------------------------------------------------
// For a vector of S members of 5 values each: max_m sqrt(sum_{i<5} (x w)^2 / 5),
// the largest of the members' own weighted RMS norms (the serial vector's
// N_VWrmsNorm applied to each member; for S = 1 it is that norm bit for bit).
// sqrt and /5 are monotone and correctly rounded, so the maximum is taken
// over the sums and one square root suffices. A NaN anywhere is returned as
// NaN, as the serial norm would, so that the step fails instead of passing.
constexpr int kMember = PlantIntegrator::kSize;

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
  const double sum = MaxMemberSum(N_VGetLength_Serial(x), N_VGetArrayPointer_Serial(x),
                                  N_VGetArrayPointer_Serial(w), nullptr);
  return SUNRsqrt(sum / static_cast<sunrealtype>(kMember));
}

sunrealtype MemberMaxWrmsNormMask(N_Vector x, N_Vector w, N_Vector id) {
  const double sum = MaxMemberSum(N_VGetLength_Serial(x), N_VGetArrayPointer_Serial(x),
                                  N_VGetArrayPointer_Serial(w), N_VGetArrayPointer_Serial(id));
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

// The element-wise operations ARKODE and CVODE call several times per step
// (copies, the error weights 1 / (rtol |y| + atol)). The serial versions are
// compiled for any target and cost ~8 instructions per element; these are
// the same arithmetic (so the same bits), in loops the compiler vectorises,
// including the serial N_VScale's and N_VLinearSum's special cases.
void BatchScale(sunrealtype c, N_Vector x, N_Vector z) {
  const sunindextype n = N_VGetLength_Serial(z);
  const double* xd = N_VGetArrayPointer_Serial(x);
  double* zd = N_VGetArrayPointer_Serial(z);
  if (c == 1.0) {
    if (xd != zd) std::copy(xd, xd + n, zd);
    return;
  }
  // c = -1 negates: -x and -1 * x are the same number.
  for (sunindextype j = 0; j < n; ++j) zd[j] = c * xd[j];
}

void BatchAbs(N_Vector x, N_Vector z) {
  const sunindextype n = N_VGetLength_Serial(z);
  const double* xd = N_VGetArrayPointer_Serial(x);
  double* zd = N_VGetArrayPointer_Serial(z);
  for (sunindextype j = 0; j < n; ++j) zd[j] = std::abs(xd[j]);
}

void BatchInv(N_Vector x, N_Vector z) {
  const sunindextype n = N_VGetLength_Serial(z);
  const double* xd = N_VGetArrayPointer_Serial(x);
  double* zd = N_VGetArrayPointer_Serial(z);
  for (sunindextype j = 0; j < n; ++j) zd[j] = 1.0 / xd[j];
}

void BatchAddConst(N_Vector x, sunrealtype b, N_Vector z) {
  const sunindextype n = N_VGetLength_Serial(z);
  const double* xd = N_VGetArrayPointer_Serial(x);
  double* zd = N_VGetArrayPointer_Serial(z);
  for (sunindextype j = 0; j < n; ++j) zd[j] = xd[j] + b;
}

// z = a x + b y with the serial version's cases: a = b gives a (x + y) and
// a = -b gives a (x - y), which round differently from a x + b y; a or b = 1
// and -1 are exact either way.
void BatchLinearSum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z) {
  const sunindextype n = N_VGetLength_Serial(z);
  const double* xd = N_VGetArrayPointer_Serial(x);
  const double* yd = N_VGetArrayPointer_Serial(y);
  double* zd = N_VGetArrayPointer_Serial(z);
  const bool unit = a == 1.0 || a == -1.0 || b == 1.0 || b == -1.0;
  if (!unit && a == b) {
    for (sunindextype j = 0; j < n; ++j) zd[j] = a * (xd[j] + yd[j]);
  } else if (!unit && a == -b) {
    for (sunindextype j = 0; j < n; ++j) zd[j] = a * (xd[j] - yd[j]);
  } else {
    for (sunindextype j = 0; j < n; ++j) zd[j] = a * xd[j] + b * yd[j];
  }
}

void BatchConst(sunrealtype c, N_Vector z) {
  double* zd = N_VGetArrayPointer_Serial(z);
  std::fill(zd, zd + N_VGetLength_Serial(z), c);
}

// CVODE's Nordsieck-array updates: Z_i = a_i x + Y_i and Z_i = c_i X_i.
int BatchScaleAddMulti(int nvec, sunrealtype* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  const sunindextype n = N_VGetLength_Serial(x);
  const double* xd = N_VGetArrayPointer_Serial(x);
  for (int i = 0; i < nvec; ++i) {
    const double ai = a[i];
    const double* yd = N_VGetArrayPointer_Serial(Y[i]);
    double* zd = N_VGetArrayPointer_Serial(Z[i]);
    for (sunindextype j = 0; j < n; ++j) zd[j] = ai * xd[j] + yd[j];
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
  for (sunindextype j = 0; j < n; ++j) {
    double acc = cc[0] * xx[0][j];
    for (int i = 1; i < kVectors; ++i) acc += cc[i] * xx[i][j];
    z[j] = acc;  // every x_i[j] is read before z[j] is written: z may be any X_i
  }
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
  for (int i = 0; i < nvec; ++i) x[i] = N_VGetArrayPointer_Serial(X[i]);
  const sunindextype n = N_VGetLength_Serial(z);
  double* zd = N_VGetArrayPointer_Serial(z);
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

// ---- the batch's BDF linear algebra ---------------------------------------------
// The members do not couple, so Newton's matrix I - gamma J is block diagonal
// with one 5 x 5 block per member. SUNDIALS' dense matrix would cost O(S^3)
// per factorisation and its band matrix (half-bandwidth 4) ran at 49k
// instructions per factorisation for S = 16, 12 times the standalone runs'
// cost; this matrix stores the blocks (column-major, 25 per member) and the
// solver factors each by partial-pivoting LU (Eigen's PartialPivLU took 1100
// instructions per 5 x 5 block; the fixed-size loops below a fraction).
struct BlockMatrixContent {
  sunindextype members = 0;
  std::vector<double> data;  // 25 per member
};

BlockMatrixContent& Blocks(SUNMatrix A) { return *static_cast<BlockMatrixContent*>(A->content); }

SUNMatrix NewBlockMatrix(sunindextype members, SUNContext ctx);

SUNMatrix_ID BlockGetId(SUNMatrix) { return SUNMATRIX_CUSTOM; }

SUNMatrix BlockClone(SUNMatrix A) {
  try {
    return NewBlockMatrix(Blocks(A).members, A->sunctx);
  } catch (...) {
    return nullptr;
  }
}

void BlockDestroy(SUNMatrix A) {
  delete static_cast<BlockMatrixContent*>(A->content);
  A->content = nullptr;
  SUNMatFreeEmpty(A);
}

int BlockZero(SUNMatrix A) {
  std::fill(Blocks(A).data.begin(), Blocks(A).data.end(), 0.0);
  return 0;
}

int BlockCopy(SUNMatrix A, SUNMatrix B) {  // B = A
  Blocks(B).data = Blocks(A).data;
  return 0;
}

int BlockScaleAdd(sunrealtype c, SUNMatrix A, SUNMatrix B) {  // A = c A + B
  std::vector<double>& a = Blocks(A).data;
  const std::vector<double>& b = Blocks(B).data;
  for (std::size_t i = 0; i < a.size(); ++i) a[i] = c * a[i] + b[i];
  return 0;
}

int BlockScaleAddI(sunrealtype c, SUNMatrix A) {  // A = c A + I
  BlockMatrixContent& M = Blocks(A);
  for (double& v : M.data) v *= c;
  for (sunindextype m = 0; m < M.members; ++m) {
    for (int i = 0; i < kMember; ++i) M.data[static_cast<std::size_t>(25 * m + 6 * i)] += 1.0;
  }
  return 0;
}

int BlockSpace(SUNMatrix A, long* real_words, long* int_words) {
  *real_words = static_cast<long>(Blocks(A).data.size());
  *int_words = 1;
  return 0;
}

SUNMatrix NewBlockMatrix(sunindextype members, SUNContext ctx) {
  SUNMatrix A = SUNMatNewEmpty(ctx);
  if (!A) return nullptr;
  A->ops->getid = BlockGetId;
  A->ops->clone = BlockClone;
  A->ops->destroy = BlockDestroy;
  A->ops->zero = BlockZero;
  A->ops->copy = BlockCopy;
  A->ops->scaleadd = BlockScaleAdd;
  A->ops->scaleaddi = BlockScaleAddI;
  A->ops->space = BlockSpace;
  auto* content = new (std::nothrow) BlockMatrixContent;
  if (!content) {
    SUNMatFreeEmpty(A);
    return nullptr;
  }
  content->members = members;
  content->data.assign(static_cast<std::size_t>(25 * members), 0.0);
  A->content = content;
  return A;
}

// In-place LU with partial pivoting of one 5 x 5 block (column-major):
// P A = L U, L unit lower (below the diagonal), U on and above it. Returns
// false for a zero pivot (singular block).
bool FactorBlock(double* A, int* pivot) {
  auto at = [A](int row, int col) -> double& { return A[kMember * col + row]; };
#pragma GCC unroll 5
  for (int k = 0; k < kMember; ++k) {
    int p = k;
    double best = std::abs(at(k, k));
#pragma GCC unroll 5
    for (int i = k + 1; i < kMember; ++i) {
      const double v = std::abs(at(i, k));
      if (v > best) {
        best = v;
        p = i;
      }
    }
    pivot[k] = p;
    if (!(best > 0.0)) return false;
    if (p != k) {
#pragma GCC unroll 5
      for (int j = 0; j < kMember; ++j) std::swap(at(k, j), at(p, j));
    }
    const double inv = 1.0 / at(k, k);
#pragma GCC unroll 5
    for (int i = k + 1; i < kMember; ++i) at(i, k) *= inv;
#pragma GCC unroll 5
    for (int j = k + 1; j < kMember; ++j) {
      const double akj = at(k, j);
#pragma GCC unroll 5
      for (int i = k + 1; i < kMember; ++i) at(i, j) -= at(i, k) * akj;
    }
  }
  return true;
}

// x = A^-1 b for a block factored by FactorBlock (x may be b).
void SolveBlock(const double* LU, const int* pivot, const double* b, double* x) {
  auto at = [LU](int row, int col) { return LU[kMember * col + row]; };
  double y[kMember];
  for (int i = 0; i < kMember; ++i) y[i] = b[i];
  for (int k = 0; k < kMember; ++k) std::swap(y[k], y[pivot[k]]);
  for (int i = 1; i < kMember; ++i) {
    for (int j = 0; j < i; ++j) y[i] -= at(i, j) * y[j];
  }
  for (int i = kMember - 1; i >= 0; --i) {
    for (int j = i + 1; j < kMember; ++j) y[i] -= at(i, j) * y[j];
    y[i] /= at(i, i);
  }
  for (int i = 0; i < kMember; ++i) x[i] = y[i];
}

struct BlockSolverContent {
  std::vector<int> pivots;  // 5 per member
  sunindextype last_flag = 0;
};

BlockSolverContent& Solvers(SUNLinearSolver S) {
  return *static_cast<BlockSolverContent*>(S->content);
}

SUNLinearSolver_Type BlockSolverType(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID BlockSolverId(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
int BlockSolverInitialize(SUNLinearSolver S) {
  Solvers(S).last_flag = 0;
  return 0;
}

// Factors every block of A = I - gamma J in place (CVODE rebuilds A from its
// saved J before each set-up). A singular block is a recoverable failure, as
// SUNDIALS' dense solver reports it: CVODE then retries with a smaller step.
int BlockSolverSetup(SUNLinearSolver S, SUNMatrix A) {
  BlockSolverContent& L = Solvers(S);
  BlockMatrixContent& M = Blocks(A);
  L.pivots.resize(static_cast<std::size_t>(kMember * M.members));
  for (sunindextype m = 0; m < M.members; ++m) {
    if (!FactorBlock(M.data.data() + 25 * m, L.pivots.data() + kMember * m)) {
      L.last_flag = kMember * m + 1;
      return SUNLS_LUFACT_FAIL;
    }
  }
  L.last_flag = 0;
  return 0;  // success (SUNLS_SUCCESS in SUNDIALS 6, SUN_SUCCESS in 7)
}

int BlockSolverSolve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, sunrealtype) {
  BlockSolverContent& L = Solvers(S);
  const BlockMatrixContent& M = Blocks(A);
  const double* bd = N_VGetArrayPointer_Serial(b);
  double* xd = N_VGetArrayPointer_Serial(x);
  for (sunindextype m = 0; m < M.members; ++m) {
    SolveBlock(M.data.data() + 25 * m, L.pivots.data() + kMember * m, bd + kMember * m,
               xd + kMember * m);
  }
  L.last_flag = 0;
  return 0;  // success (SUNLS_SUCCESS in SUNDIALS 6, SUN_SUCCESS in 7)
}

sunindextype BlockSolverLastFlag(SUNLinearSolver S) { return Solvers(S).last_flag; }

int BlockSolverFree(SUNLinearSolver S) {
  if (!S) return 0;
  delete static_cast<BlockSolverContent*>(S->content);
  S->content = nullptr;
  SUNLinSolFreeEmpty(S);
  return 0;
}

SUNLinearSolver NewBlockSolver(SUNContext ctx) {
  SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
  if (!S) return nullptr;
  S->ops->gettype = BlockSolverType;
  S->ops->getid = BlockSolverId;
  S->ops->initialize = BlockSolverInitialize;
  S->ops->setup = BlockSolverSetup;
  S->ops->solve = BlockSolverSolve;
  S->ops->lastflag = BlockSolverLastFlag;
  S->ops->free = BlockSolverFree;
  auto* content = new (std::nothrow) BlockSolverContent;
  if (!content) {
    SUNLinSolFreeEmpty(S);
    return nullptr;
  }
  S->content = content;
  return S;
}

// ---- what the single and the batched integrator share ----------------------
// The SUNDIALS objects over one N_Vector that wraps the caller's array, the
// first-step guess carried from interval to interval, and the run's counters.
struct Solver {
  IntegratorOptions options;
  std::string* error = nullptr;  // where the callbacks put their messages
  // Optional: the right-hand side's own message, kept apart from `error`
  // (which SUNDIALS' error handler overwrites) and appended to a failure.
  std::string* rhs_error = nullptr;
  double last_step = 0.0;  // last accepted step: the next interval's first guess
  IntegratorStats total;   // over the whole run
  // Declaration order is destruction order reversed: the context outlives
  // every object created in it.
  std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter> ctx;
  std::unique_ptr<_generic_N_Vector, VectorDeleter> y;
  std::unique_ptr<_generic_SUNMatrix, MatrixDeleter> A;
  std::unique_ptr<_generic_SUNLinearSolver, LinSolDeleter> LS;
  std::unique_ptr<_generic_SUNNonlinearSolver, NonlinSolDeleter> NLS;
  std::unique_ptr<void, CvodeDeleter> cvode;
  std::unique_ptr<void, ErkDeleter> erk;
};

// `block_jacobian` null: one plant (SUNDIALS' own norm and vector
// operations, a dense difference-quotient BDF Jacobian). Otherwise members of
// 5 values: the member-max norm and the vector operations above, and for BDF
// the block-diagonal matrix and solver with this analytic Jacobian.
void SetUp(Solver& m, const IntegratorOptions& options, double t0, double* data, sunindextype n,
           CVRhsFn rhs, void* user_data, std::string* error, CVLsJacFn block_jacobian) {
  const bool batch = block_jacobian != nullptr;
  m.options = options;
  m.error = error;
  SUNContext ctx = nullptr;
#if SUNDIALS_VERSION_MAJOR >= 7
  Check(SUNContext_Create(SUN_COMM_NULL, &ctx), "SUNContext_Create");
#else
  Check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
#endif
  m.ctx.reset(ctx);
  // The N_Vector wraps the caller's own array: no copies in or out per sample.
  m.y.reset(CheckPtr(N_VMake_Serial(n, data, ctx), "N_VMake_Serial"));
  // Fused vector operations: one N_VLinearCombination instead of a chain of
  // N_VLinearSum calls per stage. With 5-element vectors the per-call overhead
  // is what costs, so this is measurable (README, benchmark).
  Check(N_VEnableFusedOps_Serial(m.y.get(), SUNTRUE), "N_VEnableFusedOps_Serial");
  if (batch) {
    // Every vector the integrator clones from y copies these operations.
    N_Vector_Ops ops = m.y->ops;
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

  if (options.method == IntegratorMethod::kErk) {
    m.erk.reset(CheckPtr(ERKStepCreate(rhs, t0, m.y.get(), ctx), "ERKStepCreate"));
    void* mem = m.erk.get();
    Check(ERKStepSetTableNum(mem, ARKODE_DORMAND_PRINCE_7_4_5), "ERKStepSetTableNum");
    Check(ERKStepSStolerances(mem, options.rtol, options.atol), "ERKStepSStolerances");
    Check(ERKStepSetUserData(mem, user_data), "ERKStepSetUserData");
    Check(ERKStepSetMaxNumSteps(mem, options.max_steps), "ERKStepSetMaxNumSteps");
#if SUNDIALS_VERSION_MAJOR < 7
    Check(ERKStepSetErrHandlerFn(mem, CaptureError, error), "ERKStepSetErrHandlerFn");
#endif
  } else {
    const int lmm = options.method == IntegratorMethod::kAdams ? CV_ADAMS : CV_BDF;
    m.cvode.reset(CheckPtr(CVodeCreate(lmm, ctx), "CVodeCreate"));
    void* mem = m.cvode.get();
#if SUNDIALS_VERSION_MAJOR < 7
    Check(CVodeSetErrHandlerFn(mem, CaptureError, error), "CVodeSetErrHandlerFn");
#endif
    Check(CVodeInit(mem, rhs, t0, m.y.get()), "CVodeInit");
    Check(CVodeSStolerances(mem, options.rtol, options.atol), "CVodeSStolerances");
    Check(CVodeSetUserData(mem, user_data), "CVodeSetUserData");
    Check(CVodeSetMaxNumSteps(mem, options.max_steps), "CVodeSetMaxNumSteps");
    if (options.method == IntegratorMethod::kAdams) {
      // Non-stiff plant (time constants ~0.25 s against 10 ms samples): a
      // fixed-point corrector needs no Jacobian or linear solve.
      m.NLS.reset(CheckPtr(SUNNonlinSol_FixedPoint(m.y.get(), 0, ctx), "SUNNonlinSol_FixedPoint"));
      Check(CVodeSetNonlinearSolver(mem, m.NLS.get()), "CVodeSetNonlinearSolver");
    } else if (!batch) {
      m.A.reset(CheckPtr(SUNDenseMatrix(n, n, ctx), "SUNDenseMatrix"));
      m.LS.reset(CheckPtr(SUNLinSol_Dense(m.y.get(), m.A.get(), ctx), "SUNLinSol_Dense"));
      Check(CVodeSetLinearSolver(mem, m.LS.get(), m.A.get()), "CVodeSetLinearSolver");
    } else {
      m.A.reset(CheckPtr(NewBlockMatrix(n / kMember, ctx), "NewBlockMatrix"));
      m.LS.reset(CheckPtr(NewBlockSolver(ctx), "NewBlockSolver"));
      Check(CVodeSetLinearSolver(mem, m.LS.get(), m.A.get()), "CVodeSetLinearSolver");
      Check(CVodeSetJacFn(mem, block_jacobian), "CVodeSetJacFn");
    }
  }
}

// Integrates m.y (in place) from t0 to t1 as a fresh initial-value problem.
bool Advance(Solver& m, double t0, double t1, std::string* error) {
  m.error->clear();
  if (m.rhs_error) m.rhs_error->clear();
  sunrealtype t_reached = t0;
  int flag = 0;
  const char* call = "";
  // First-step guess from the previous interval, capped at the interval: it
  // saves the method's own initial-step estimation (extra RHS evaluations) at
  // every restart. Measured (README): ERK takes one step per 10 ms sample;
  // CVODE with the previous interval's *initial* step has 300x fewer
  // error-test failures than with its final step.
  const double h0 = m.last_step > 0 ? std::min(m.last_step, t1 - t0) : 0.0;
  if (m.erk) {
    void* mem = m.erk.get();
    // ERKStepReset restarts the one-step method at (t0, z) with the new input
    // (the FSAL stage is recomputed) and keeps the step-size history; a full
    // ERKStepReInit also re-validates the Butcher table at every sample.
    if ((flag = ERKStepReset(mem, t0, m.y.get())) < 0) call = "ERKStepReset";
    else if ((flag = ERKStepSetInitStep(mem, h0)) < 0) call = "ERKStepSetInitStep";
    else if ((flag = ERKStepSetStopTime(mem, t1)) < 0) call = "ERKStepSetStopTime";
    else if ((flag = ERKStepEvolve(mem, t1, m.y.get(), &t_reached, ARK_NORMAL)) < 0) call = "ERKStepEvolve";
    else {
      sunrealtype h = 0;
      if (ERKStepGetCurrentStep(mem, &h) >= 0) m.last_step = h;
    }
  } else {
    void* mem = m.cvode.get();
    if ((flag = CVodeReInit(mem, t0, m.y.get())) < 0) call = "CVodeReInit";
    else if ((flag = CVodeSetInitStep(mem, h0)) < 0) call = "CVodeSetInitStep";
    else if ((flag = CVodeSetStopTime(mem, t1)) < 0) call = "CVodeSetStopTime";
    else if ((flag = CVode(mem, t1, m.y.get(), &t_reached, CV_NORMAL)) < 0) call = "CVode";
    else {
      // A restart begins at order 1, so the step the previous interval
      // *started* with is the right guess, not the high-order step it ended with.
      sunrealtype h = 0;
      if (CVodeGetActualInitStep(mem, &h) >= 0) m.last_step = h;
    }
  }
  if (flag < 0) {
    if (error) {
      std::ostringstream os;
      os << call << " failed with flag " << flag << " at t = " << t_reached;
      if (!m.error->empty()) os << ": " << *m.error;
      if (m.rhs_error && !m.rhs_error->empty()) os << " (" << *m.rhs_error << ")";
      *error = os.str();
    }
    return false;
  }
  long v = 0;
  if (m.erk) {
    // A reset keeps ERKStep's counters: they are totals already.
    void* mem = m.erk.get();
    if (ERKStepGetNumSteps(mem, &v) >= 0) m.total.steps = v;
    if (ERKStepGetNumRhsEvals(mem, &v) >= 0) m.total.rhs_evals = v;
    if (ERKStepGetNumErrTestFails(mem, &v) >= 0) m.total.error_test_failures = v;
  } else {
    // CVodeReInit zeroes CVODE's counters: sum them over the intervals.
    void* mem = m.cvode.get();
    if (CVodeGetNumSteps(mem, &v) >= 0) m.total.steps += v;
    if (CVodeGetNumRhsEvals(mem, &v) >= 0) m.total.rhs_evals += v;
    if (CVodeGetNumErrTestFails(mem, &v) >= 0) m.total.error_test_failures += v;
  }
  return true;
}

}  // namespace

// ---- one plant ---------------------------------------------------------------

struct PlantIntegrator::Impl {
  RhsData data;
  double z[kSize] = {0, 0, 0, 0, 0};
  Solver solver;
};

PlantIntegrator::PlantIntegrator(const MobileManipulator& model, const IntegratorOptions& options,
                                 double t0, const double* z0)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.data.model = &model;
  std::memcpy(m.z, z0, sizeof(m.z));
  SetUp(m.solver, options, t0, m.z, kSize, PlatformRhs, &m.data, &m.data.error, nullptr);
}

PlantIntegrator::~PlantIntegrator() = default;

bool PlantIntegrator::Advance(double t0, double t1, const Input& U, double* z, std::string* error) {
  Impl& m = *impl_;
  m.data.U = U;
  std::memcpy(m.z, z, sizeof(m.z));
  if (!cleggtune::Advance(m.solver, t0, t1, error)) return false;
  std::memcpy(z, m.z, sizeof(m.z));
  return true;
}

IntegratorStats PlantIntegrator::stats() const { return impl_->solver.total; }

void PlatformJacobian(PlatformMode mode, double a, double kv, const double* B, const double* z,
                      double u_c, double omega_c, double* J, const double* N) {
  // f = [u c - a w s, u s + a w c, w, f_u, f_w] (eqs. 4-6, 9), c = cos psi,
  // s = sin psi; on the kinematic platform u, w are the held commands.
  std::fill(J, J + 25, 0.0);
  auto at = [J](int row, int col) -> double& { return J[5 * col + row]; };
  const double c = std::cos(z[2]), s = std::sin(z[2]);
  const bool kinematic = mode == PlatformMode::kKinematic;
  const double u = kinematic ? u_c : z[3];
  const double w = kinematic ? omega_c : z[4];
  at(0, 2) = -u * s - a * w * c;
  at(1, 2) = u * c - a * w * s;
  if (kinematic) return;
  at(0, 3) = c;
  at(0, 4) = -a * s;
  at(1, 3) = s;
  at(1, 4) = a * c;
  at(2, 4) = 1.0;
  if (mode == PlatformMode::kCompensated && !N) {
    // The inner loop cancels eq. 9 with the plant's own B: u' = kv (u_c - u),
    // w' = kv (w_c - w).
    at(3, 3) = -kv;
    at(4, 4) = -kv;
  } else if (mode == PlatformMode::kCompensated) {
    // With the inner loop's B = N: u' = ((B3 - N3) w^2 - (B4 - N4) u + N1 kv (u_c - u)) / B1,
    // w' = (-(B5 - N5) u w - (B6 - N6) w + N2 kv (w_c - w)) / B2.
    at(3, 3) = (-(B[3] - N[3]) - N[0] * kv) / B[0];
    at(3, 4) = 2.0 * (B[2] - N[2]) * w / B[0];
    at(4, 3) = -(B[4] - N[4]) * w / B[1];
    at(4, 4) = (-(B[4] - N[4]) * u - (B[5] - N[5]) - N[1] * kv) / B[1];
  } else {
    // u' = (B3 w^2 - B4 u + u_r) / B1,  w' = (-B5 u w - B6 w + w_r) / B2.
    at(3, 3) = -B[3] / B[0];
    at(3, 4) = 2.0 * B[2] * w / B[0];
    at(4, 3) = -B[4] * w / B[1];
    at(4, 4) = (-B[4] * u - B[5]) / B[1];
  }
}

// ---- S plants in lockstep ------------------------------------------------------
namespace {

// What the right-hand side needs of one member, contiguous.
struct MemberRhs {
  double B[6] = {0, 0, 0, 0, 0, 0};  // eq. 9
  double N[6] = {0, 0, 0, 0, 0, 0};  // the `compensated` inner loop's B (nominal_B, or B)
  double U[2] = {0, 0};              // held [u_c, omega_c]
  // psi at the interval's start and its cosine and sine (see BatchDerivative).
  double psi0 = 0.0, cos0 = 1.0, sin0 = 0.0;
  bool active = true;  // false: zero derivative
};

struct BatchRhsData {
  int size = 0;
  PlatformMode mode = PlatformMode::kDynamic;
  double a = 0.0;   // m, point of interest ahead of the axle (shared geometry)
  double kv = 0.0;  // 1/s, `compensated` inner-loop gain
  bool nominal = false;  // the inner loop's B is nominal_B, not each member's own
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

// d/dt [x, y, psi, u, omega] of every member: eqs. 4-6 and 9 with SPEC's
// velocity references, the arithmetic of MobileManipulator::PlatformDerivative
// in the same order (only cos psi and sin psi are computed as above).
// Returns the first active member with a non-finite state, or -1.
template <PlatformMode kMode>
int BatchDerivative(const BatchRhsData& d, const double* __restrict z, double* __restrict dz) {
  int bad = -1;
  const double a = d.a;
  const double kv = d.kv;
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
    const double u = kMode == PlatformMode::kKinematic ? p.U[0] : zm[3];
    const double w = kMode == PlatformMode::kKinematic ? p.U[1] : zm[4];
    double c, s;
    CosSinNear(zm[2], p, &c, &s);
    dm[0] = u * c - a * w * s;
    dm[1] = u * s + a * w * c;
    dm[2] = w;
    if constexpr (kMode == PlatformMode::kKinematic) {
      dm[3] = 0.0;
      dm[4] = 0.0;
    } else {
      const double* B = p.B;
      const double zu = zm[3], zw = zm[4];
      double u_r = p.U[0], w_r = p.U[1];
      if constexpr (kMode == PlatformMode::kCompensated) {
        const double* N = p.N;
        u_r = N[0] * kv * (p.U[0] - zu) - N[2] * zw * zw + N[3] * zu;
        w_r = N[1] * kv * (p.U[1] - zw) + N[4] * zu * zw + N[5] * zw;
      }
      dm[3] = (B[2] * zw * zw - B[3] * zu + u_r) / B[0];
      dm[4] = (-B[4] * zu * zw - B[5] * zw + w_r) / B[1];
    }
  }
  return bad;
}

int BatchRhs(sunrealtype /*t*/, N_Vector y, N_Vector ydot, void* user_data) {
  auto* data = static_cast<BatchRhsData*>(user_data);
  try {
    const double* z = N_VGetArrayPointer_Serial(y);
    double* dz = N_VGetArrayPointer_Serial(ydot);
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
      data->rhs_error = "non-finite plant state of member " + std::to_string(bad);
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
  const double* z = N_VGetArrayPointer_Serial(y);
  BlockMatrixContent& M = Blocks(J);
  for (int m = 0; m < data->size; ++m) {
    const MemberRhs& p = data->members[static_cast<std::size_t>(m)];
    double* block = M.data.data() + 25 * m;
    if (!p.active) {
      std::fill(block, block + 25, 0.0);
      continue;
    }
    PlatformJacobian(data->mode, data->a, data->kv, p.B, z + kMember * m, p.U[0], p.U[1], block,
                     data->nominal ? p.N : nullptr);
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
  m.data.a = shared.a;
  m.data.kv = shared.velocity_loop_gain;
  m.data.nominal = shared.nominal_B.has_value();
  m.data.members.resize(S);
  for (std::size_t i = 0; i < S; ++i) {
    ManipulatorParameters p = shared;
    p.B = B[i];
    std::string why;
    if (!p.IsValid(&why)) {
      throw std::invalid_argument("batch member " + std::to_string(i) + ": invalid plant: " + why);
    }
    std::copy(B[i].begin(), B[i].end(), m.data.members[i].B);
    const std::array<double, 6>& N = shared.nominal_B ? *shared.nominal_B : B[i];
    std::copy(N.begin(), N.end(), m.data.members[i].N);
  }
  m.z.assign(z0, z0 + kMemberSize * S);
  SetUp(m.solver, options, t0, m.z.data(), static_cast<sunindextype>(m.z.size()), BatchRhs,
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
  return cleggtune::Advance(impl_->solver, t0, t1, error);
}

IntegratorStats BatchedPlantIntegrator::stats() const { return impl_->solver.total; }

}  // namespace cleggtune
