// Vector operations for CVODE's small serial vectors (a closed loop has 6 to a few tens of
// states). SUNDIALS' documented extension point is the N_Vector's table of operations: this
// replaces the hot ones of an NVECTOR_SERIAL vector (linear sums, scaling, the weighted RMS
// norm, the fused linear combination and scale-add) by inline loops. Every replacement takes the
// same branches and does the same floating-point operations in the same order as the serial
// implementation of SUNDIALS 6.x (z = c (x + y) when a == b, y += a x when z == y, ...), so
// results are bit-identical to it; what goes is the per-call overhead that dominates at this
// size. Vectors cloned from `v` (CVODE's own work vectors) inherit the table.
#pragma once

#include <nvector/nvector_serial.h>

namespace pkmlab {

// Installs the small-vector operations on a serial vector; returns false when `v` is not one.
bool use_small_vector_ops(N_Vector v);

}  // namespace pkmlab
