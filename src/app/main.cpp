// The kestrel executable.
#include <mpi.h>

#include "app/simulation.hpp"

#include <cstdlib>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

// MPI is initialised only when a launcher (mpirun, srun) started this process: a plain
// single-process run then skips Open MPI's singleton start-up (about a second here).
static bool started_by_mpi_launcher() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "SLURM_STEP_ID"})
    if (std::getenv(v)) return true;
  return false;
}

// Large arrays from the heap, and freed memory kept by the process. By default glibc maps each
// large array on its own (above a threshold it adjusts as blocks are freed) and gives freed
// memory back to the kernel, and the next array of that size faults its pages in again. A
// run allocates and frees particle-sized arrays over and over (the outputs' copies of the
// state, the rebuilds' scratch), and the steps' time came to depend on it: the 64^3 Sedov
// steps took 20.9 s with every large array mapped on its own against 18.1 s with glibc's
// choice here and 17.7 s with this, and an unrelated change of allocations cost them 8-10 %
// through glibc's choice (docs/performance.md, 2026-12-22). The footprint stays at the run's
// peak, which it reaches anyway. (Arrays above 32 MiB, in runs above 4M particles, are still
// mapped on their own.)
static void keep_freed_memory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
}

int main(int argc, char** argv) {
  keep_freed_memory();
  const bool mpi = started_by_mpi_launcher();
  if (mpi) {
    int provided = 0;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  }
  const int code = kestrel::kestrel_main(argc, argv);
  if (mpi) MPI_Finalize();
  return code;
}
