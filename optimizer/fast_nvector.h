#pragma once
/// @file
/// Vector operations for short serial N_Vectors as Eigen expressions (SSE2 packets, reductions
/// in several partial sums): the optimizer's augmented systems have 10–60 entries per vector
/// and CVODES spends a third of a solve in these loops, which the library compiles as scalar
/// code for any x86-64 CPU. Measured on Table 3.3's PWL-4: the whole `gradeflow optimize`
/// process takes about 40 % less CPU time (docs/optimizer.md "Sensitivities").

#include <nvector/nvector_serial.h>

namespace gradeflow::optimizer::internal {

/// Replaces the hot operations in v's table (a serial vector) by the ones here: linear sum,
/// scale, abs, inverse, weighted RMS norm, scale-add-multi and scale of a vector array. Every
/// vector cloned from v afterwards (CVODES clones its Nordsieck array, weights and work vectors
/// from the state vector it is initialized with) has them too. The results equal the
/// library's to rounding (the norm sums in another order).
void InstallFastVectorOps(N_Vector v);

}  // namespace gradeflow::optimizer::internal
