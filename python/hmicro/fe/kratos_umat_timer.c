/*
 * Timing shim for the share of a Kratos run spent in the UMAT (hmicro.fe.kratos, footing
 * with profile=True). Kratos loads this library as UDSM_NAME and calls its umat_; the shim
 * forwards every call to umat_ of the library named by HMICRO_TIMED_LIBRARY, adds up the
 * wall time of the calls (CLOCK_MONOTONIC), and at unload writes "calls N seconds S" to the
 * file named by HMICRO_TIMER_OUT. A measuring tool, not part of the kernel: one counter per
 * process, for a single-threaded host.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

typedef void (*umat_fn)(void *, void *, void *, void *, void *, void *, void *, void *, void *,
                        void *, void *, void *, void *, void *, void *, void *, void *, void *,
                        void *, void *, void *, void *, void *, void *, void *, void *, void *,
                        void *, void *, void *, void *, void *, void *, void *, void *, void *,
                        void *, size_t);

static umat_fn real_umat;
static double seconds;
static long calls;

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9*(double)t.tv_nsec;
}

void umat_(void *a1, void *a2, void *a3, void *a4, void *a5, void *a6, void *a7, void *a8,
           void *a9, void *a10, void *a11, void *a12, void *a13, void *a14, void *a15,
           void *a16, void *a17, void *a18, void *a19, void *a20, void *a21, void *a22,
           void *a23, void *a24, void *a25, void *a26, void *a27, void *a28, void *a29,
           void *a30, void *a31, void *a32, void *a33, void *a34, void *a35, void *a36,
           void *a37, size_t len) {
    if (!real_umat) {
        const char *path = getenv("HMICRO_TIMED_LIBRARY");
        void *h = path ? dlopen(path, RTLD_NOW | RTLD_LOCAL) : NULL;
        real_umat = h ? (umat_fn)dlsym(h, "umat_") : NULL;
        if (!real_umat) {
            fprintf(stderr, "umat timer: cannot load umat_ from HMICRO_TIMED_LIBRARY=%s\n",
                    path ? path : "(unset)");
            abort();
        }
    }
    double t0 = now();
    real_umat(a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11, a12, a13, a14, a15, a16, a17, a18,
              a19, a20, a21, a22, a23, a24, a25, a26, a27, a28, a29, a30, a31, a32, a33, a34,
              a35, a36, a37, len);
    seconds += now() - t0;
    calls++;
}

__attribute__((destructor)) static void report(void) {
    const char *out = getenv("HMICRO_TIMER_OUT");
    FILE *f = out ? fopen(out, "w") : NULL;
    if (f) {
        fprintf(f, "calls %ld seconds %.9f\n", calls, seconds);
        fclose(f);
    }
}
