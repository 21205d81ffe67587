#include "sim/block_linear_solver.h"

#include <algorithm>
#include <cmath>
#include <new>
#include <utility>
#include <vector>

#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>

#include "cleggtune/model/platform_rhs.h"

namespace cleggtune::sundials {
namespace {

constexpr int kMember = kPlatformSize;

// SUNDIALS' dense matrix would cost O(S^3)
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
  const double* bd = NV_DATA_S(b);
  double* xd = NV_DATA_S(x);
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

}  // namespace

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

double* MatrixBlock(SUNMatrix A, sunindextype member) {
  return Blocks(A).data.data() + 25 * member;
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

}  // namespace cleggtune::sundials
