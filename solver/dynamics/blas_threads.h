// The BLAS under UMFPACK and CHOLMOD (prox_newton.cpp) and under the performance profile's solvers
// (reference/fclib_profile.cpp) runs on one thread.
//
// Debian's libblas.so.3 is an alternative: the reference BLAS, or OpenBLAS (pthread, OpenMP or serial). The
// Siconos numerics package that install-deps installs depends on libopenblas0, i.e. the pthread OpenBLAS,
// which then takes the alternative (priority 100 against the reference's 10). The pthread OpenBLAS starts a thread
// per core and spins or yields between calls. Beside the solver's own OpenMP threads, or any other process on
// this 2-core machine, that cost far more than it gained on UMFPACK's frontal matrices (measured on the
// 500-fragment grain's 3006-row system, numeric factorisation alone: 55 ms on an idle machine with 2 OpenBLAS
// threads; with the other core busy, 2645 ms with 2 threads and 67 ms with the serial OpenBLAS; README, "The
// contact solve"). The solver's parallelism is its own; the BLAS's is turned off for the whole process.
#pragma once

namespace crush::detail {

// Sets the BLAS in this process to one thread when it is OpenBLAS (found at run time by the symbol
// openblas_set_num_threads; a BLAS without it, such as the reference one, is single-threaded already).
// Idempotent and thread-safe; returns true when OpenBLAS was found.
bool use_single_threaded_blas();

// The BLAS's thread count when it is OpenBLAS (openblas_get_num_threads), else -1.
int openblas_threads();

}  // namespace crush::detail
