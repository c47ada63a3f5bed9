/* How many threads the kernels use (OpenMP's team size), and OpenBLAS's
 * pool apart from them (where OpenBLAS is the BLAS; its functions are
 * looked up weakly, so the reference BLAS links too). */
#include "seqmorph.h"

#ifdef _OPENMP
#include <omp.h>
#endif

extern void openblas_set_num_threads(int count) __attribute__((weak));
extern int openblas_get_num_threads(void) __attribute__((weak));

sm_status sm_set_thread_count(int count)
{
    if (count < 1)
        return SM_ERR_BAD_COUNT;
#ifdef _OPENMP
    omp_set_num_threads(count);
#endif
    return SM_OK;
}

int sm_thread_count(void)
{
#ifdef _OPENMP
    return omp_get_max_threads();
#else
    return 1;
#endif
}

sm_status sm_set_blas_thread_count(int count)
{
    if (count < 1)
        return SM_ERR_BAD_COUNT;
    if (openblas_set_num_threads)
        openblas_set_num_threads(count);
    return SM_OK;
}

int sm_blas_thread_count(void)
{
    return openblas_get_num_threads ? openblas_get_num_threads() : -1;
}
