/*
 * A host as careless as Kratos GeoMechanics: calls the Fortran-ABI umat_ (with its hidden
 * CMNAME length), hmicro_umat and the PLAXIS-format User_Mod of libhmicro_umat with NULL for
 * every pointer such a host leaves NULL, for tests/hosts/test_hostmem.py.
 *
 * Usage: test_hostmem MODE < "nprops props[nprops]"   (MODE below). The results go to stdout
 * as "key value ..." lines; the library's messages go to stderr.
 *   ok        one increment through umat_ with NULLs; "same 1" if STRESS, STATEV and DDSDDE
 *             equal those of hmicro_update bit for bit
 *   fatal1    a fatal call (PROPS(2) = KN made negative) with CMNAME "ABCDEFGH", hidden length 1
 *   fatal3    the same with hidden length 3
 *   recover   a refused increment (strain 0.2 > DE_MAX) with PNEWDT NULL: "unchanged 1" if
 *             STRESS and STATEV came back bit for bit
 *   pnewdt    the same with a PNEWDT: "pnewdt <value>"
 *   cumat     hmicro_umat with NULL for everything it may be given as NULL, CMNAME included
 *   names     PLAXIS' GetModelCount, GetModelName, GetParamName, GetParamUnit,
 *             GetStateVarName (Pascal strings in 255-character buffers)
 *   udsm      User_Mod tasks 4 and 5 with NULL state pointers, then 1, 3, 2 on one increment
 *             with a yz shear; "udsm_stress_diff", "udsm_d_diff" against hmicro_update with
 *             the PLAXIS order (xy, yz, zx) turned into the UMAT's (12, 13, 23)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "hmicro.h"

/* gfortran's ABI for the Fortran umat: every argument by reference, then the hidden length */
void umat_(double *stress, double *statev, double *ddsdde, double *sse, double *spd,
           double *scd, double *rpl, double *ddsddt, double *drplde, double *drpldt,
           const double *stran, const double *dstran, const double *time, const double *dtime,
           const double *temp, const double *dtemp, const double *predef, const double *dpred,
           const char *cmname, const int *ndi, const int *nshr, const int *ntens,
           const int *nstatv, const double *props, const int *nprops, const double *coords,
           const double *drot, double *pnewdt, const double *celent, const double *dfgrd0,
           const double *dfgrd1, const int *noel, const int *npt, const int *layer,
           const int *kspt, const int *kstep, const int *kinc, size_t cmname_len);

/* Kratos' spellings (the header declares PLAXIS' GetParamCount, GetStateVarCount) */
void getparamcount(int *imod, int *nparam);
void getstatevarcount(int *imod, int *nvar);
/* PLAXIS' naming routines: a 255-character buffer, first character = length */
void GetModelCount(int *nmod);
void GetModelName(int *imod, char *name);
void GetParamName(int *imod, int *iparam, char *name);
void GetParamUnit(int *imod, int *iparam, char *unit);
void GetStateVarName(int *imod, int *ivar, char *name);

static double props[64];
static int nprops;

/* Kratos' call: NTENS = 6, NULL for everything it does not own, CMNAME one character */
static void kratos_like_call(double *stress, double *statev, int nstatv, double *ddsdde,
                             const double *dstran, const char *cmname, size_t len,
                             double *pnewdt) {
    int ndi = 3, nshr = 3, ntens = 6, noel = 0, npt = 0, kstep = 1, kinc = 1;
    double sse = 0, spd = 0, scd = 0, time = 0, dtime = 1, stran[6] = {0};
    umat_(stress, statev, ddsdde, &sse, &spd, &scd, NULL, NULL, NULL, NULL, stran, dstran,
          &time, &dtime, NULL, NULL, NULL, NULL, cmname, &ndi, &nshr, &ntens, &nstatv, props,
          &nprops, NULL, NULL, pnewdt, NULL, NULL, NULL, &noel, &npt, NULL, NULL, &kstep,
          &kinc, len);
}

static int need_nstatv(void) {
    int n = 0, st = 0;
    hmicro_nstatv(props, nprops, &n, &st);
    return n;
}

int main(int argc, char **argv) {
    if (argc < 2 || scanf("%d", &nprops) != 1 || nprops > 64) return 2;
    for (int i = 0; i < nprops; i++) if (scanf("%lf", &props[i]) != 1) return 2;
    const char *mode = argv[1];
    int nstatv = need_nstatv();
    if (nstatv <= 0) return 3;
    double *statev = calloc((size_t)nstatv, sizeof(double));
    double *sv2 = calloc((size_t)nstatv, sizeof(double));
    double *sv3 = calloc((size_t)nstatv, sizeof(double));
    double p0 = 200e3;
    double stress[6] = {-p0, -p0, -p0, 0, 0, 0}, s2[6], dd[36], dd2[36];
    double dstran[6] = {-2e-4, 0.5e-4, 0, 0, 0, 0};
    char name[9] = "ABCDEFGH";
    int nsub, status;
    double info[4];

    if (props[0] == 2) { dstran[1] = -0.5e-4; dstran[2] = 1e-4; dstran[5] = 1.5e-4; }
    /* initialise the state (first call) the way a host does, then work from there */
    double zero[6] = {0};
    kratos_like_call(stress, statev, nstatv, dd, zero, name, 1, NULL);

    if (!strcmp(mode, "ok")) {
        memcpy(s2, stress, sizeof s2);
        memcpy(sv2, statev, (size_t)nstatv*sizeof(double));
        kratos_like_call(stress, statev, nstatv, dd, dstran, name, 1, NULL);
        hmicro_update(6, nstatv, nprops, s2, sv2, dd2, dstran, props, &nsub, &status, info);
        int same = status == 0 && !memcmp(s2, stress, sizeof s2) &&
                   !memcmp(sv2, statev, (size_t)nstatv*sizeof(double)) &&
                   !memcmp(dd, dd2, sizeof dd);
        printf("stress %.17g %.17g %.17g\n", stress[0], stress[1], stress[2]);
        printf("same %d\n", same);
    } else if (!strcmp(mode, "fatal1") || !strcmp(mode, "fatal3")) {
        memcpy(s2, stress, sizeof s2);
        memcpy(sv2, statev, (size_t)nstatv*sizeof(double));
        props[1] = -props[1];
        kratos_like_call(stress, statev, nstatv, dd, dstran, name, mode[5] == '1' ? 1 : 3, NULL);
        printf("unchanged %d\n", !memcmp(s2, stress, sizeof s2) &&
               !memcmp(sv2, statev, (size_t)nstatv*sizeof(double)));
    } else if (!strcmp(mode, "recover") || !strcmp(mode, "pnewdt")) {
        double big[6] = {-0.2, 0, 0, 0, 0, 0}, pnewdt = 1.0;
        memcpy(s2, stress, sizeof s2);
        memcpy(sv2, statev, (size_t)nstatv*sizeof(double));
        kratos_like_call(stress, statev, nstatv, dd, big, name, 1,
                         mode[0] == 'p' ? &pnewdt : NULL);
        printf("unchanged %d\n", !memcmp(s2, stress, sizeof s2) &&
               !memcmp(sv2, statev, (size_t)nstatv*sizeof(double)));
        if (mode[0] == 'p') printf("pnewdt %.17g\n", pnewdt);
        /* without PNEWDT, DDSDDE is the tangent of a zero increment from the state as it was */
        hmicro_update(6, nstatv, nprops, s2, sv2, dd2, zero, props, &nsub, &status, info);
        printf("zero_tangent %d\n", status == 0 && !memcmp(dd, dd2, sizeof dd));
    } else if (!strcmp(mode, "cumat")) {
        int ndi = 3, nshr = 3, ntens = 6;
        memcpy(s2, stress, sizeof s2);
        memcpy(sv2, statev, (size_t)nstatv*sizeof(double));
        hmicro_umat(stress, statev, dd, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, dstran,
                    NULL, NULL, NULL, NULL, NULL, NULL, NULL, &ndi, &nshr, &ntens, &nstatv,
                    props, &nprops, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL,
                    NULL, NULL);
        hmicro_update(6, nstatv, nprops, s2, sv2, dd2, dstran, props, &nsub, &status, info);
        printf("same %d\n", status == 0 && !memcmp(s2, stress, sizeof s2) &&
               !memcmp(sv2, statev, (size_t)nstatv*sizeof(double)));
        /* and a fatal one: the message with an empty material name, nothing written */
        props[1] = -props[1];
        hmicro_umat(stress, statev, dd, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, dstran,
                    NULL, NULL, NULL, NULL, NULL, NULL, NULL, &ndi, &nshr, &ntens, &nstatv,
                    props, &nprops, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL,
                    NULL, NULL);
        printf("after_fatal %d\n", !memcmp(s2, stress, sizeof s2));
        /* a refused increment with PNEWDT NULL: DDSDDE the zero-increment tangent */
        props[1] = -props[1];
        double big[6] = {-0.2, 0, 0, 0, 0, 0};
        hmicro_umat(stress, statev, dd, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, big,
                    NULL, NULL, NULL, NULL, NULL, NULL, NULL, &ndi, &nshr, &ntens, &nstatv,
                    props, &nprops, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL,
                    NULL, NULL);
        memcpy(s2, stress, sizeof s2);
        memcpy(sv2, statev, (size_t)nstatv*sizeof(double));
        hmicro_update(6, nstatv, nprops, s2, sv2, dd2, zero, props, &nsub, &status, info);
        printf("refused_tangent %d\n", status == 0 && !memcmp(dd, dd2, sizeof dd));
    } else if (!strcmp(mode, "names")) {
        int nmod = 0, imod = (int)props[0];
        char buf[256];
        GetModelCount(&nmod);
        printf("models %d\n", nmod);
        memset(buf, '#', sizeof buf);
        GetModelName(&imod, buf);
        printf("model %d %.*s\n", buf[0], buf[0], buf + 1);
        for (int i = 1; i <= nprops; i++) {
            char unit[256];
            memset(buf, '#', sizeof buf);
            GetParamName(&imod, &i, buf);
            GetParamUnit(&imod, &i, unit);
            printf("param %d %.*s %.*s\n", i, buf[0], buf + 1, unit[0], unit + 1);
        }
        int four = 4;
        GetStateVarName(&imod, &four, buf);
        printf("statevar4 %.*s last %d\n", buf[0], buf + 1, buf[255] == '#');
    } else if (!strcmp(mode, "udsm")) {
        int imod = (int)props[0], zero_i = 0, one = 1, task, nparam = 0, nvar = 0;
        int ipl = 0, nstat = 0, nonsym = -1, istrsdep = -1, itimedep = -1, itang = -1, iabort = 0;
        int prj[1] = {0};
        double x = 0, t0 = 0, dt = 1, swp0 = 0, swp = 0, bulkw = 0;
        double sig0[6] = {-p0, -1.2*p0, -0.9*p0, 0, 0, 0}, sig[6], deps[6], D[36];
        getparamcount(&imod, &nparam);
        getstatevarcount(&imod, &nvar);
        printf("paramcount %d %d\n", nparam, nvar);
        task = 4;
        User_Mod(&task, &imod, &zero_i, &one, &one, &one, &one, &x, &x, &x, &t0, &dt, props,
                 sig0, &swp0, NULL, zero, D, &bulkw, sig, &swp, NULL, &ipl, &nstat, &nonsym,
                 &istrsdep, &itimedep, &itang, prj, &zero_i, &iabort);
        printf("nstat %d %d abort %d\n", nstat, nstatv, iabort);
        task = 5;
        User_Mod(&task, &imod, &zero_i, &one, &one, &one, &one, &x, &x, &x, &t0, &dt, props,
                 sig0, &swp0, NULL, zero, D, &bulkw, sig, &swp, NULL, &ipl, &nstat, &nonsym,
                 &istrsdep, &itimedep, &itang, prj, &zero_i, &iabort);
        printf("attributes %d %d %d %d abort %d\n", nonsym, istrsdep, itimedep, itang, iabort);
        /* 1: initialise StVar0 from Sig0 */
        memset(sv2, 0, (size_t)nstatv*sizeof(double));
        task = 1;
        User_Mod(&task, &imod, &zero_i, &one, &one, &one, &one, &x, &x, &x, &t0, &dt, props,
                 sig0, &swp0, sv2, zero, D, &bulkw, sig, &swp, sv3, &ipl, &nstat, &nonsym,
                 &istrsdep, &itimedep, &itang, prj, &zero_i, &iabort);
        printf("init abort %d\n", iabort);
        /* the same through hmicro_update, in UMAT order */
        double u[6], ude[6], udd[36];
        static const int perm[6] = {0, 1, 2, 3, 5, 4};
        for (int i = 0; i < 6; i++) u[i] = sig0[perm[i]];
        memset(statev, 0, (size_t)nstatv*sizeof(double));
        hmicro_update(6, nstatv, nprops, u, statev, udd, zero, props, &nsub, &status, info);
        printf("init_same %d\n", !memcmp(statev, sv2, (size_t)nstatv*sizeof(double)));
        /* 1 again (a later phase): the state built is left as it is */
        User_Mod(&task, &imod, &zero_i, &one, &one, &one, &one, &x, &x, &x, &t0, &dt, props,
                 sig0, &swp0, sv2, zero, D, &bulkw, sig, &swp, sv3, &ipl, &nstat, &nonsym,
                 &istrsdep, &itimedep, &itang, prj, &zero_i, &iabort);
        printf("init_again_same %d\n", !memcmp(statev, sv2, (size_t)nstatv*sizeof(double)) &&
               !memcmp(sv3, sv2, (size_t)nstatv*sizeof(double)));
        /* an increment in PLAXIS order: yz shear (and xy for the 2D model) */
        for (int i = 0; i < 6; i++) deps[i] = 0;
        deps[0] = -1e-4; deps[1] = -0.5e-4;
        if (imod == 2) { deps[2] = 0.3e-4; deps[4] = 2e-4; deps[5] = -0.4e-4; deps[3] = 0.7e-4; }
        else deps[3] = 1.5e-4;
        task = 3;
        User_Mod(&task, &imod, &zero_i, &one, &one, &one, &one, &x, &x, &x, &t0, &dt, props,
                 sig0, &swp0, sv2, deps, D, &bulkw, sig, &swp, sv3, &ipl, &nstat, &nonsym,
                 &istrsdep, &itimedep, &itang, prj, &zero_i, &iabort);
        task = 2;
        User_Mod(&task, &imod, &zero_i, &one, &one, &one, &one, &x, &x, &x, &t0, &dt, props,
                 sig0, &swp0, sv2, deps, D + 0, &bulkw, sig, &swp, sv3, &ipl, &nstat, &nonsym,
                 &istrsdep, &itimedep, &itang, prj, &zero_i, &iabort);
        printf("stress abort %d ipl %d\n", iabort, ipl);
        for (int i = 0; i < 6; i++) { u[i] = sig0[perm[i]]; ude[i] = deps[perm[i]]; }
        hmicro_update(6, nstatv, nprops, u, statev, udd, ude, props, &nsub, &status, info);
        double ds = 0, dD = 0, smax = 0, Dmax = 0;
        for (int i = 0; i < 6; i++) {
            ds = fmax(ds, fabs(sig[i] - u[perm[i]]));
            smax = fmax(smax, fabs(u[i]));
            for (int j = 0; j < 6; j++) {
                dD = fmax(dD, fabs(D[i + 6*j] - udd[perm[i] + 6*perm[j]]));
                Dmax = fmax(Dmax, fabs(udd[i + 6*j]));
            }
        }
        printf("udsm_stress_diff %.3g %.6g\n", ds, smax);
        printf("udsm_d_diff %.3g %.6g\n", dD, Dmax);
        printf("udsm_state_same %d\n", !memcmp(statev, sv3, (size_t)nstatv*sizeof(double)));
        printf("sig %.17g %.17g %.17g %.17g %.17g %.17g\n", sig[0], sig[1], sig[2], sig[3],
               sig[4], sig[5]);
        /* a fatal one: iAbort = 1, Sig = Sig0 */
        props[1] = -props[1];
        task = 2;
        User_Mod(&task, &imod, &zero_i, &one, &one, &one, &one, &x, &x, &x, &t0, &dt, props,
                 sig0, &swp0, sv2, deps, D, &bulkw, sig, &swp, sv3, &ipl, &nstat, &nonsym,
                 &istrsdep, &itimedep, &itang, prj, &zero_i, &iabort);
        printf("fatal abort %d sig_is_sig0 %d\n", iabort, !memcmp(sig, sig0, sizeof sig));
    } else {
        return 2;
    }
    free(statev); free(sv2); free(sv3);
    return 0;
}
