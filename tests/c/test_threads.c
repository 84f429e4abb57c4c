/* Re-entrancy of the kernel under real threads: NTHREADS POSIX threads call hmicro_update on
 * their own material points, all at the same time (a barrier releases them together), many
 * thousand times each, with no Python in between. Their final stresses must equal, bit for
 * bit, those of the same paths run one thread after another. Any shared mutable state in the
 * kernel (SAVE, module variables, static buffers) would make them differ.
 *
 * The concurrent threads get a stack of stack_kib KiB (0: the system's default), so that the
 * kernel's stack use can be checked against small thread stacks (musl's default is 128 KiB).
 * nstatv may exceed what the model needs: the extra entries must be left untouched (they are
 * filled with a marker and checked).
 *
 * stdin: nprops, props..., ntens, nstatv, p0, nthreads, ncalls, nrepeat [, stack_kib]
 * stdout: "OK <max relative difference>" or "MISMATCH ..." (exit 1). */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hmicro.h"

#define MARKER 12345.678

typedef struct {
  int id, ntens, nstatv, nprops, ncalls, nneed;
  const double *props;
  double p0;
  double stress[6];
  int status;
  pthread_barrier_t *barrier;
} job_t;

static void *run(void *arg) {
  job_t *j = (job_t *)arg;
  double *statev = calloc((size_t)j->nstatv, sizeof(double));
  double ddsdde[36], dstran[6] = {0}, info[4];
  int nsub = 0, k;
  for (k = j->nneed; k < j->nstatv; k++) statev[k] = MARKER;
  for (k = 0; k < j->ntens; k++) j->stress[k] = (k < 3) ? -j->p0 : 0.0;
  /* a different path per thread: compression with lateral expansion and shear, unloading in
     the last quarter */
  dstran[0] = -1e-5 * (1.0 + 0.1 * j->id);
  dstran[1] = 0.4e-5 * (1.0 + 0.05 * j->id);
  dstran[3] = 0.2e-5 * (j->id - 3);
  if (j->barrier) pthread_barrier_wait(j->barrier);
  j->status = 0;
  for (k = 0; k < j->ncalls; k++) {
    double d[6];
    int i;
    double sgn = (k < 3 * j->ncalls / 4) ? 1.0 : -0.5;
    for (i = 0; i < 6; i++) d[i] = sgn * dstran[i];
    hmicro_update(j->ntens, j->nstatv, j->nprops, j->stress, statev, ddsdde, d, j->props, &nsub,
                  &j->status, info);
    if (j->status != 0) break;
  }
  for (k = j->nneed; k < j->nstatv; k++)
    if (statev[k] != MARKER) j->status = -1;
  free(statev);
  return NULL;
}

int main(void) {
  int nprops, ntens, nstatv, nthreads, ncalls, nrepeat, i, t, r, k, stack_kib = 0, nneed;
  int st0;
  pthread_attr_t attr;
  double p0, props[32], ref[64][6], worst = 0.0;
  if (scanf("%d", &nprops) != 1 || nprops > 32) return 2;
  for (i = 0; i < nprops; i++)
    if (scanf("%lf", &props[i]) != 1) return 2;
  if (scanf("%d %d %lf %d %d %d", &ntens, &nstatv, &p0, &nthreads, &ncalls, &nrepeat) != 6 ||
      nthreads > 64)
    return 2;
  if (scanf("%d", &stack_kib) != 1) stack_kib = 0;
  hmicro_nstatv(props, nprops, &nneed, &st0);
  if (st0 != 0 || nneed > nstatv) return 2;
  pthread_attr_init(&attr);
  if (stack_kib > 0 && pthread_attr_setstacksize(&attr, (size_t)stack_kib * 1024) != 0) return 2;
  job_t jobs[64];
  pthread_t th[64];
  /* reference: one thread after the other */
  for (t = 0; t < nthreads; t++) {
    job_t j = {t, ntens, nstatv, nprops, ncalls, nneed, props, p0, {0}, 0, NULL};
    run(&j);
    if (j.status != 0) {
      printf("STATUS %d in thread %d (sequential)\n", j.status, t);
      return 1;
    }
    memcpy(ref[t], j.stress, sizeof(ref[t]));
  }
  for (r = 0; r < nrepeat; r++) {
    pthread_barrier_t barrier;
    pthread_barrier_init(&barrier, NULL, (unsigned)nthreads);
    for (t = 0; t < nthreads; t++) {
      job_t j = {t, ntens, nstatv, nprops, ncalls, nneed, props, p0, {0}, 0, &barrier};
      jobs[t] = j;
      if (pthread_create(&th[t], &attr, run, &jobs[t]) != 0) return 2;
    }
    for (t = 0; t < nthreads; t++) pthread_join(th[t], NULL);
    pthread_barrier_destroy(&barrier);
    for (t = 0; t < nthreads; t++) {
      if (jobs[t].status != 0) {
        printf("STATUS %d in thread %d (concurrent)\n", jobs[t].status, t);
        return 1;
      }
      for (k = 0; k < ntens; k++) {
        double d = fabs(jobs[t].stress[k] - ref[t][k]);
        if (d != 0.0) {
          printf("MISMATCH repeat %d thread %d component %d: %.17g vs %.17g\n", r, t, k,
                 jobs[t].stress[k], ref[t][k]);
          return 1;
        }
        if (fabs(ref[t][k]) > 0) worst = fmax(worst, d / fabs(ref[t][k]));
      }
    }
  }
  printf("OK %g\n", worst);
  return 0;
}
