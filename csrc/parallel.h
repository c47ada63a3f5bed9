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

#endif
