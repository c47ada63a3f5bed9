/* Cage deformation against a direct triple loop, for one and many frames. */
#include "check.h"

int main(void)
{
    enum { N = 37, C = 11, F = 5 };
    double w[N * C], cages[F * C * 3], out[F * N * 3];
    unsigned rng = 3;
    for (size_t i = 0; i < N * C; i++)
        w[i] = uniform(&rng, -0.5, 1.0);
    for (size_t i = 0; i < F * C * 3; i++)
        cages[i] = uniform(&rng, -3.0, 3.0);

    for (size_t frames = 1; frames <= F; frames += F - 1) {
        CHECK(sm_cage_deform(out, w, N, C, cages, frames) == SM_OK);
        double worst = 0.0;
        for (size_t f = 0; f < frames; f++)
            for (size_t i = 0; i < N; i++)
                for (int k = 0; k < 3; k++) {
                    double expect = 0.0;
                    for (size_t j = 0; j < C; j++)
                        expect += w[i * C + j] * cages[(f * C + j) * 3 + k];
                    worst = fmax(worst, fabs(out[(f * N + i) * 3 + k] - expect));
                }
        CHECK(worst < 1e-12);
    }
    CHECK(sm_cage_deform(out, w, 0, C, cages, F) == SM_ERR_BAD_COUNT);
    cages[4] = NAN;
    CHECK(sm_cage_deform(out, w, N, C, cages, F) == SM_ERR_NOT_FINITE);
    return check_report("test_cage_deform");
}
