/* Internal: when a kernel's loop is worth a team of threads.
 *
 * With passive waiting (seqmorph sets OMP_WAIT_POLICY=PASSIVE, as a Blender
 * session or a render farm needs) the team sleeps between loops, and waking
 * it costs some 60 microseconds: the time of about 2,000 point-triangle
 * evaluations. A loop of less than SM_PARALLEL_WORK such units runs on the
 * calling thread alone (measured on closest points: 100 queries took 216 us
 * on 2 threads and 196 us on one, 1,000 took 1.45 ms and 2.24 ms). Loops
 * whose iterations differ in cost, or may share a core with another
 * program, hand out chunks dynamically, so a thread that is held up does
 * not hold the loop up. */
#ifndef SM_PARALLEL_H
#define SM_PARALLEL_H

#define SM_PARALLEL_WORK 65536.0

#ifdef _OPENMP
#include <omp.h>
#endif

/* A library called between sm_serial_begin and sm_serial_end runs its
 * OpenMP loops on the calling thread alone. CHOLMOD's supernodal
 * factorization asks for a team of 4 (CHOLMOD_OMP_NUM_THREADS, compiled in,
 * whatever the team size is set to) at every supernode, and each such loop
 * woke the sleeping team: some 65,000 futex calls a factorization of the
 * 135k-vertex template fitting's matrix, refactored in 0.60 s with them and
 * in 0.345 s alone. max-active-levels-var is the calling thread's own (OpenMP
 * 5.0; GCC 11's libgomp on), so kernels running on other threads keep
 * their teams. */
static inline int sm_serial_begin(void)
{
#ifdef _OPENMP
    int levels = omp_get_max_active_levels();
    omp_set_max_active_levels(0);
    return levels;
#else
    return 0;
#endif
}

static inline void sm_serial_end(int levels)
{
#ifdef _OPENMP
    omp_set_max_active_levels(levels);
#else
    (void)levels;
#endif
}

#endif
