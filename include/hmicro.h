/*
 * hmicro.h - C interface of the hmicro kernel (the micromechanical models of Nicot & Darve).
 *
 * Link with the shared library shipped in the Python package:
 *   gcc -I"$(python -c 'import hmicro; print(hmicro.include_path())')" prog.c \
 *       "$(python -c 'import hmicro; print(hmicro.library_path())')" -Wl,-rpath,<its dir>
 *
 * Conventions (those of an Abaqus UMAT): tension positive; Voigt order 11, 22, 33, 12
 * (ntens = 4) or 11, 22, 33, 12, 13, 23 (ntens = 6); engineering shear strains;
 * DDSDDE column-major (Fortran order). PROPS and STATEV layouts: docs/hosts/c.md, or
 * `hmicro layout --markdown`.
 *
 * What ntens means depends on PROPS(1), the model:
 *   MODEL = 0 (isotropic linear elasticity, 3D; PROPS = 0, E, NU, P0; NSTATV = 3): ntens = 6
 *     or 4, every component may be non-zero. No soil model: an analytic answer for host tests.
 *   MODEL = 1 (H-microdirectional, 2D): plane strain. ntens = 4, or ntens = 6 for plane-strain
 *     elements that the host expands to 3D; with ntens = 6 the out-of-plane increments 33, 13
 *     and 23 must be zero (status HMICRO_ERR_OUT_OF_PLANE otherwise). Plane stress is refused.
 *   MODEL = 2 (microdirectional, 3D): ntens = 6 is a full 3D state and every component of the
 *     increment may be non-zero; ntens = 4 (11, 22, 33, 12) serves plane-strain and
 *     axisymmetric elements, where the 13 and 23 strains vanish by symmetry.
 *
 * Every entry is re-entrant (no global state) and may be called from several threads.
 * Status codes: 0 = ok; 10..19 = recoverable (increment refused, stress and state unchanged:
 * retry with a smaller increment); 20..29 = fatal configuration or input errors.
 */
#ifndef HMICRO_H
#define HMICRO_H

#ifdef __cplusplus
extern "C" {
#endif

#define HMICRO_OK 0
#define HMICRO_ERR_NONFINITE_STRAIN 10
#define HMICRO_ERR_INCREMENT_TOO_LARGE 11
#define HMICRO_ERR_NO_CONVERGENCE 12
#define HMICRO_ERR_NPROPS 20
#define HMICRO_ERR_BAD_MODEL 21
#define HMICRO_ERR_BAD_PARAMETER 22
#define HMICRO_ERR_NSTATV 23
#define HMICRO_ERR_NTENS 24
#define HMICRO_ERR_INADMISSIBLE_INITIAL 25
#define HMICRO_ERR_INITIAL_STRESS 26
#define HMICRO_ERR_OUT_OF_PLANE 27
#define HMICRO_ERR_STATE 28

/* Length of the longest message returned by hmicro_message, without the NUL. */
#define HMICRO_MSG_LEN 480

/*
 * The Abaqus UMAT with C linkage: all arguments by reference as in Fortran, CMNAME a
 * char[80] without the hidden length argument. On a recoverable failure PNEWDT is set in
 * (0, 1); on a fatal one a message goes to stderr and PNEWDT = 1e-6. SSE gets the specific
 * work of the increment. (The Fortran-ABI symbol umat_ is exported too: a C host calling it
 * passes CMNAME's length as a trailing size_t, which umat_ reads no further than; without it
 * the name in messages is cut at whatever that argument slot holds.) Every pointer the
 * kernel does not need may be NULL (a Kratos-like host), CMNAME, SSE, PNEWDT, NOEL and NPT
 * included; with PNEWDT NULL every failure is reported by the message alone.
 */
void hmicro_umat(double *stress, double *statev, double *ddsdde, double *sse, double *spd,
                 double *scd, double *rpl, double *ddsddt, double *drplde, double *drpldt,
                 const double *stran, const double *dstran, const double *time,
                 const double *dtime, const double *temp, const double *dtemp,
                 const double *predef, const double *dpred, const char *cmname,
                 const int *ndi, const int *nshr, const int *ntens, const int *nstatv,
                 const double *props, const int *nprops, const double *coords,
                 const double *drot, double *pnewdt, const double *celent,
                 const double *dfgrd0, const double *dfgrd1, const int *noel, const int *npt,
                 const int *layer, const int *kspt, const int *kstep, const int *kinc);

/*
 * One material point, the status returned instead of printed. On the first call statev must
 * be zero: the state is then built from `stress` (or from P0 in PROPS if stress is zero).
 * nsub: sub-increments used; info[4]: details for hmicro_message.
 */
void hmicro_update(int ntens, int nstatv, int nprops, double *stress, double *statev,
                   double *ddsdde, const double *dstran, const double *props, int *nsub,
                   int *status, double *info);

/*
 * npt independent points with the same PROPS, in one call. Arrays are contiguous, point after
 * point: stress[npt][ntens], statev[npt][nstatv], ddsdde[npt][ntens*ntens],
 * dstran[npt][ntens], status[npt]. Each point is updated exactly as by hmicro_update (bit for
 * bit); a failed point keeps its stress and state, and the others go on. What all points
 * share is checked once (the layout, PROPS: a bad one refuses every point) and, for the
 * H-model, its direction set is made once.
 */
void hmicro_update_batch(int npt, int ntens, int nstatv, int nprops, double *stress,
                         double *statev, double *ddsdde, const double *dstran,
                         const double *props, int *status);

/*
 * hmicro_update_batch with what hmicro_update returns besides: nsub[npt] and info[npt][4] of
 * every point, so that a refused point can be reported with hmicro_message(status[i],
 * &info[4*i], ...) without calling again. Bit for bit the same stress, state and tangent.
 */
void hmicro_update_batch_info(int npt, int ntens, int nstatv, int nprops, double *stress,
                              double *statev, double *ddsdde, const double *dstran,
                              const double *props, int *nsub, int *status, double *info);

/* Validate PROPS; nstatv = state variables needed (*DEPVAR), 0 with status != 0 if invalid. */
void hmicro_nstatv(const double *props, int nprops, int *nstatv, int *status);

/* A message a user can act on for (status, info), NUL-terminated in buf[buflen]. */
void hmicro_message(int status, const double *info, const double *props, int nprops,
                    char *buf, int buflen);

/* Short name of a status ("OK", "NSTATV", ...) and whether it is recoverable (1) or not. */
void hmicro_status_name(int status, char *buf, int buflen, int *recoverable);

/*
 * PLAXIS-format user-defined soil model (UDSM), in the same library (docs/hosts/plaxis.md).
 * Exported as User_Mod, USER_MOD, user_mod and user_mod_ (and GetParamCount /
 * GETPARAMCOUNT / getparamcount / getparamcount_, GetStateVarCount / ... alike; also
 * GetModelCount, GetModelName, GetParamName, GetParamUnit, GetStateVarName, GetStateVarUnit).
 * PLAXIS conventions: tension positive; order xx, yy, zz, xy, yz, zx; engineering shear;
 * d is the 6x6 stiffness in Fortran (column) order. imod = 1: H-model, 2: microdirectional;
 * props are the UMAT's PROPS (props[0] = imod). idtask: 1 initialise stvar0 from sig0,
 * 2 stresses, 3 tangent, 4 nstat, 5 attributes, 6 elastic tangent. stvar0 and stvar may be NULL
 * for tasks 4 and 5. iabort = 1 on a fatal error (message on stderr); a refused increment
 * gives sig = sig0 and stvar = stvar0 with iabort = 0 (the host's step does not converge).
 */
void User_Mod(int *idtask, int *imod, int *isundr, int *istep, int *iter, int *iel, int *ipt,
              double *x, double *y, double *z, double *time0, double *dtime,
              const double *props, double *sig0, double *swp0, double *stvar0, double *deps,
              double *d, double *bulkw, double *sig, double *swp, double *stvar, int *ipl,
              int *nstat, int *nonsym, int *istrsdep, int *itimedep, int *itang, int *iprjdir,
              int *iprjlen, int *iabort);
/* Number of parameters of model imod (10 for the H-model, 11 for the microdirectional). */
void GetParamCount(int *imod, int *nparam);
/* Number of named state variables (the state header; the per-direction blocks follow). */
void GetStateVarCount(int *imod, int *nvar);

#ifdef __cplusplus
}
#endif

#endif /* HMICRO_H */
