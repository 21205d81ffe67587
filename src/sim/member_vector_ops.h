// Private (sim/): the N_Vector operations of a batch of platforms, S
// members of kPlatformSize values each, one after the other. The error norm
// is the largest of the members' own weighted RMS norms (see
// BatchedPlantIntegrator); the element-wise operations are the serial
// vector's arithmetic (the same bits) in loops the compiler vectorises.
#pragma once

#include <nvector/nvector_serial.h>

namespace cleggtune::sundials {

// Replaces y's operations (every vector the integrator clones from y copies
// them) by the member-max norm and the vectorised operations.
void UseMemberVectorOps(N_Vector y);

}  // namespace cleggtune::sundials
