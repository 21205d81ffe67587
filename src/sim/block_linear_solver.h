// Private (sim/): the batch's BDF linear algebra. The members do not
// couple, so Newton's matrix I - gamma J is block diagonal with one
// kPlatformSize x kPlatformSize block per member: a SUNMatrix that stores
// only the blocks and a direct SUNLinearSolver that factors each by
// partial-pivoting LU.
#pragma once

#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

namespace cleggtune::sundials {

// A block-diagonal matrix of `members` zero blocks, or nullptr.
SUNMatrix NewBlockMatrix(sunindextype members, SUNContext ctx);
// Member m's block of a NewBlockMatrix (25 values, column-major), for the
// Jacobian function to fill.
double* MatrixBlock(SUNMatrix A, sunindextype member);
// The solver of NewBlockMatrix systems, or nullptr.
SUNLinearSolver NewBlockSolver(SUNContext ctx);

}  // namespace cleggtune::sundials
