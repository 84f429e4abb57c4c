!> The f2py-facing layer of the Python package (module hmicro._kernel). Plain subroutines with
!> explicit-shape arrays that call the kernel; no physics. Arrays passed intent(inout) are
!> updated in place (float64, contiguous numpy arrays).

!> One UMAT call (umat_core): the same translation layer FE hosts go through.
subroutine hm_update(stress, statev, ddsdde, dstran, props, ntens, nstatv, nprops, ndi, nshr, &
                     nsub, status, info)
  use hm_kinds, only: wp
  use hm_umat, only: umat_core
  implicit none
  integer, intent(in) :: ntens, nstatv, nprops, ndi, nshr
  real(wp), intent(inout) :: stress(ntens)        !! STRESS, tension positive
  real(wp), intent(inout) :: statev(nstatv)       !! STATEV
  real(wp), intent(out) :: ddsdde(ntens, ntens)   !! DDSDDE
  real(wp), intent(in) :: dstran(ntens)           !! DSTRAN, engineering shear
  real(wp), intent(in) :: props(nprops)           !! PROPS
  integer, intent(out) :: nsub                    !! sub-increments used
  integer, intent(out) :: status                  !! HM_OK = 0 or an error code
  real(wp), intent(out) :: info(4)                !! details for hm_message
  call umat_core(stress, statev, ddsdde, dstran, props, ndi, nshr, nsub, status, info)
end subroutine hm_update

!> npt UMAT calls with the same PROPS in one call (hm_umat:umat_core_batch, the C entry
!> hmicro_update_batch): point i is column i (stress(:, i), statev(:, i), dstran(:, i)), that is
!> row i of a C-ordered numpy array (npt, ntens); each point is updated in place exactly as one
!> hm_update call would update it (a refused point keeps its STRESS and STATEV, status(i) /= 0).
!> NDI = 3, NSHR = NTENS - 3.
subroutine hm_update_batch(stress, statev, ddsdde, dstran, props, ntens, nstatv, nprops, npt, &
                           status)
  use hm_kinds, only: wp
  use hm_umat, only: umat_core_batch
  implicit none
  integer, intent(in) :: ntens, nstatv, nprops, npt
  real(wp), intent(inout) :: stress(ntens, npt)          !! STRESS per point, tension positive
  real(wp), intent(inout) :: statev(nstatv, npt)         !! STATEV per point
  real(wp), intent(inout) :: ddsdde(ntens, ntens, npt)   !! DDSDDE per point (written)
  real(wp), intent(in) :: dstran(ntens, npt)             !! DSTRAN per point
  real(wp), intent(in) :: props(nprops)                  !! PROPS, shared by all points
  integer, intent(inout) :: status(npt)                  !! HM_OK = 0 or an error code (written)
  if (npt < 1) return
  call umat_core_batch(stress, statev, ddsdde, dstran, props, 3, ntens - 3, status)
end subroutine hm_update_batch

!> One UMAT call from the state (stress0, statev0), which is left as it is: the new STRESS and
!> STATEV come back as new arrays with DDSDDE. For MaterialPoint.trial/update, whose two
!> layouts are NTENS = 4 (NDI = 3, NSHR = 1) and NTENS = 6 (NDI = 3, NSHR = 3): NSHR = NTENS - 3
!> (the kernel refuses any other NTENS, HM_ERR_NTENS). The copies are made here and the details
!> of a refusal go to the caller's buffer `info`, so that a call allocates only the three
!> arrays it returns.
subroutine hm_trial(stress0, statev0, dstran, props, info, ntens, nstatv, nprops, stress, &
                    statev, ddsdde, nsub, status)
  use hm_kinds, only: wp
  use hm_umat, only: umat_core
  implicit none
  integer, intent(in) :: ntens, nstatv, nprops
  real(wp), intent(in) :: stress0(ntens)          !! STRESS at the start, tension positive
  real(wp), intent(in) :: statev0(nstatv)         !! STATEV at the start
  real(wp), intent(in) :: dstran(ntens)           !! DSTRAN, engineering shear
  real(wp), intent(in) :: props(nprops)           !! PROPS
  real(wp), intent(inout) :: info(4)              !! details for hm_message (written)
  real(wp), intent(out) :: stress(ntens)          !! new STRESS (STRESS0 when refused)
  real(wp), intent(out) :: statev(nstatv)         !! new STATEV (STATEV0 when refused)
  real(wp), intent(out) :: ddsdde(ntens, ntens)   !! DDSDDE
  integer, intent(out) :: nsub                    !! sub-increments used
  integer, intent(out) :: status                  !! HM_OK = 0 or an error code
  stress = stress0
  statev = statev0
  call umat_core(stress, statev, ddsdde, dstran, props, 3, ntens - 3, nsub, status, info)
end subroutine hm_trial

!> hm_trial into the caller's arrays (stress, statev, ddsdde: float64, contiguous, DDSDDE in
!> Fortran order; not those of stress0 and statev0): no array is made, for loops of trials.
subroutine hm_trial_into(stress0, statev0, dstran, props, info, stress, statev, ddsdde, ntens, &
                         nstatv, nprops, nsub, status)
  use hm_kinds, only: wp
  use hm_umat, only: umat_core
  implicit none
  integer, intent(in) :: ntens, nstatv, nprops
  real(wp), intent(in) :: stress0(ntens)          !! STRESS at the start, tension positive
  real(wp), intent(in) :: statev0(nstatv)         !! STATEV at the start
  real(wp), intent(in) :: dstran(ntens)           !! DSTRAN, engineering shear
  real(wp), intent(in) :: props(nprops)           !! PROPS
  real(wp), intent(inout) :: info(4)              !! details for hm_message (written)
  real(wp), intent(inout) :: stress(ntens)        !! new STRESS (STRESS0 when refused)
  real(wp), intent(inout) :: statev(nstatv)       !! new STATEV (STATEV0 when refused)
  real(wp), intent(inout) :: ddsdde(ntens, ntens) !! DDSDDE
  integer, intent(out) :: nsub                    !! sub-increments used
  integer, intent(out) :: status                  !! HM_OK = 0 or an error code
  stress = stress0
  statev = statev0
  call umat_core(stress, statev, ddsdde, dstran, props, 3, ntens - 3, nsub, status, info)
end subroutine hm_trial_into

!> Message for a status code.
subroutine hm_message(status, info, props, nprops, msg)
  use hm_kinds, only: wp
  use hm_material, only: material_message
  implicit none
  integer, intent(in) :: status, nprops
  real(wp), intent(in) :: info(4), props(nprops)
  character(len=480), intent(out) :: msg
  msg = material_message(status, info, props)
end subroutine hm_message

!> Name of a status code and whether a smaller increment may succeed.
subroutine hm_status_info(status, name, recoverable)
  use hm_status, only: hm_status_name, hm_status_recoverable
  implicit none
  integer, intent(in) :: status
  character(len=24), intent(out) :: name
  integer, intent(out) :: recoverable
  name = hm_status_name(status)
  recoverable = merge(1, 0, hm_status_recoverable(status))
end subroutine hm_status_info

!> Number of PROPS a model reads (0 for an id not in use).
subroutine hm_nprops(model, n)
  use hm_contract, only: model_info
  use hm_material, only: material_info
  implicit none
  integer, intent(in) :: model
  integer, intent(out) :: n
  type(model_info) :: mi
  mi = material_info(model)
  n = max(0, mi%nprops_max)
end subroutine hm_nprops

!> The models of the registry: title, PROPS needed and read, named STATEV header entries and
!> dimension (2: plane strain, 3: 3D) of model `model`; found = 0 for an id not in use.
subroutine hm_model_info(model, title, nprops_min, nprops_max, nheader, dims, found)
  use hm_contract, only: model_info
  use hm_material, only: material_info
  implicit none
  integer, intent(in) :: model
  character(len=60), intent(out) :: title
  integer, intent(out) :: nprops_min, nprops_max, nheader, dims, found
  type(model_info) :: mi
  mi = material_info(model)
  title = mi%title
  nprops_min = mi%nprops_min
  nprops_max = mi%nprops_max
  nheader = mi%nheader
  dims = mi%dims
  found = merge(1, 0, mi%id >= 0)
end subroutine hm_model_info

!> The largest model id of the registry.
subroutine hm_model_id_max(n)
  use hm_material, only: MODEL_ID_MAX
  implicit none
  integer, intent(out) :: n
  n = MODEL_ID_MAX
end subroutine hm_model_id_max

!> Name, unit and description of PROPS(i) of a model.
subroutine hm_prop_info(model, i, name, unit, desc)
  use hm_material, only: material_prop_info
  implicit none
  integer, intent(in) :: model, i
  character(len=12), intent(out) :: name
  character(len=16), intent(out) :: unit
  character(len=80), intent(out) :: desc
  call material_prop_info(model, i, name, unit, desc)
end subroutine hm_prop_info

!> Validate PROPS and return the STATEV layout they imply: entries, directions, cohorts.
subroutine hm_layout(props, nprops, nstatv, ndir, ncoh, status, info)
  use hm_kinds, only: wp
  use hm_material, only: material_layout
  implicit none
  integer, intent(in) :: nprops
  real(wp), intent(in) :: props(nprops)
  integer, intent(out) :: nstatv, ndir, ncoh, status
  real(wp), intent(out) :: info(4)
  call material_layout(props, nstatv, ndir, ncoh, status, info)
end subroutine hm_layout

!> Name, unit and meaning of STATEV(i) of a model for a layout (ndir, ncoh) of hm_layout.
subroutine hm_state_info(model, i, ndir, ncoh, name, unit, desc)
  use hm_material, only: material_state_info
  implicit none
  integer, intent(in) :: model, i, ndir, ncoh
  character(len=12), intent(out) :: name
  character(len=16), intent(out) :: unit
  character(len=80), intent(out) :: desc
  call material_state_info(model, i, ndir, ncoh, name, unit, desc)
end subroutine hm_state_info

!> Validate PROPS and return the number of state variables they need.
subroutine hm_nstatv(props, nprops, nstatv, status, info)
  use hm_kinds, only: wp
  use hm_material, only: material_nstatv
  implicit none
  integer, intent(in) :: nprops
  real(wp), intent(in) :: props(nprops)
  integer, intent(out) :: nstatv, status
  real(wp), intent(out) :: info(4)
  call material_nstatv(props, nstatv, status, info)
end subroutine hm_nstatv

!> Admissible range of ALPHA0 (deg) under isotropic stress for a friction angle (deg).
subroutine hm_alpha0_range(phi_g, amin, amax)
  use hm_kinds, only: wp, deg
  use hmod_model, only: admissible_alpha0_range
  implicit none
  real(wp), intent(in) :: phi_g
  real(wp), intent(out) :: amin, amax
  call admissible_alpha0_range(tan(phi_g*deg), amin, amax)
  amin = amin/deg
  amax = amax/deg
end subroutine hm_alpha0_range

!> Per-direction fabric of a state (angles in rad, compression-positive forces).
subroutine hm_fabric(props, statev, nprops, nstatv, ndir, theta, alpha, n1, t1, n2, d1, d2, &
                     regime, e, status)
  use hm_kinds, only: wp
  use hm_status, only: HM_OK
  use hm_material, only: material_state_check
  use hmod_props, only: hmod_params, hmod_params_from_props
  use hmod_physics, only: hmodel_fabric
  implicit none
  integer, intent(in) :: nprops, nstatv, ndir
  real(wp), intent(in) :: props(nprops), statev(nstatv)
  real(wp), intent(out) :: theta(ndir), alpha(ndir), n1(ndir), t1(ndir), n2(ndir)
  real(wp), intent(out) :: d1(ndir), d2(ndir), e(ndir)
  integer, intent(out) :: regime(ndir), status
  type(hmod_params) :: par
  integer :: bad
  theta = 0.0_wp; alpha = 0.0_wp; n1 = 0.0_wp; t1 = 0.0_wp; n2 = 0.0_wp
  d1 = 0.0_wp; d2 = 0.0_wp; e = 0.0_wp; regime = 0
  call material_state_check(props, statev, ndir, status)
  if (status == HM_OK) call hmod_params_from_props(props, par, status, bad)
  if (status /= HM_OK) return
  call hmodel_fabric(par, statev, theta, alpha, n1, t1, n2, d1, d2, regime, e)
end subroutine hm_fabric

!> Number of half-sphere direction rules.
subroutine hm_sphere_count(nr)
  use hm_sphere, only: NRULES
  implicit none
  integer, intent(out) :: nr
  nr = NRULES
end subroutine hm_sphere_count

!> Sizes and polynomial degrees of the half-sphere rules.
subroutine hm_sphere_list(nr, ndirs, degrees)
  use hm_sphere, only: NRULES, RULE_NDIR, RULE_DEGREE
  implicit none
  integer, intent(in) :: nr
  integer, intent(out) :: ndirs(nr), degrees(nr)
  ndirs = 0
  degrees = 0
  ndirs(1:min(nr, NRULES)) = RULE_NDIR(1:min(nr, NRULES))
  degrees(1:min(nr, NRULES)) = RULE_DEGREE(1:min(nr, NRULES))
end subroutine hm_sphere_list

!> Points, tangent bases and weights of the half-sphere rule with ndir directions.
subroutine hm_sphere_points(ndir, n, t1, t2, w)
  use hm_kinds, only: wp
  use hm_sphere, only: sphere_rule
  implicit none
  integer, intent(in) :: ndir
  real(wp), intent(out) :: n(3, ndir), t1(3, ndir), t2(3, ndir), w(ndir)
  call sphere_rule(ndir, n, t1, t2, w)
end subroutine hm_sphere_points

!> Per-direction state of the microdirectional model (scaled forces, stress units).
subroutine hm_md_fabric(props, statev, nprops, nstatv, ndir, n, w, g, gn, omega, regime, &
                        incone, status)
  use hm_kinds, only: wp
  use hm_status, only: HM_OK
  use hm_material, only: material_state_check
  use mdir_props, only: mdir_params, mdir_params_from_props
  use mdir_physics, only: microdir_fabric
  implicit none
  integer, intent(in) :: nprops, nstatv, ndir
  real(wp), intent(in) :: props(nprops), statev(nstatv)
  real(wp), intent(out) :: n(3, ndir), w(ndir), g(3, ndir), gn(ndir), omega(ndir), incone(ndir)
  integer, intent(out) :: regime(ndir), status
  type(mdir_params) :: par
  integer :: bad
  n = 0.0_wp; w = 0.0_wp; g = 0.0_wp; gn = 0.0_wp; omega = 0.0_wp; regime = 0; incone = 0.0_wp
  call material_state_check(props, statev, ndir, status)
  if (status == HM_OK) call mdir_params_from_props(props, par, status, bad)
  if (status /= HM_OK) return
  call microdir_fabric(par, statev, n, w, g, gn, omega, regime, incone)
end subroutine hm_md_fabric

!> The increments of one mixed-control step (hm_pointdriver:mixed_step), for hmicro.driver.
!> The record arrays are the caller's, written in place (records 1 .. nok only): Fortran-
!> ordered views of the rows of row-major (n, ...) record arrays; rec_dd holds each DDSDDE
!> transposed, i.e. the matrices themselves in a row-major (n, ntens, ntens) array.
subroutine hm_mixed_step(props, nprops, ndi, nshr, ntens, nstatv, stress, statev, strain, ddsdde, &
                         eps0, eps_end, sig0, sig_end, ctl, ncd, nc, cmat, g, fa, fb, n, tol, &
                         maxit, ihead, nh, rec_stress, rec_strain, rec_dd, rec_head, rec_iter, &
                         nok, status, info)
  use hm_kinds, only: wp
  use hm_pointdriver, only: mixed_step
  implicit none
  ! cmat and g have ncd >= 1 rows (f2py refuses empty arrays); the first nc are used
  integer, intent(in) :: nprops, ndi, nshr, ntens, nstatv, ncd, nc, n, maxit, nh
  real(wp), intent(in) :: props(nprops)                                   !! PROPS
  real(wp), intent(inout) :: stress(ntens), statev(nstatv), strain(ntens)  !! the point's state
  real(wp), intent(inout) :: ddsdde(ntens, ntens)                         !! last DDSDDE
  real(wp), intent(in) :: eps0(ntens), eps_end(ntens), sig0(ntens), sig_end(ntens) !! targets
  integer, intent(in) :: ctl(ntens)                                       !! control codes
  real(wp), intent(in) :: cmat(ncd, ntens), g(ncd), fa, fb, tol           !! constraints, tol
  integer, intent(in) :: ihead(nh)                                        !! STATEV recorded
  real(wp), intent(inout) :: rec_stress(ntens, n), rec_strain(ntens, n)   !! records
  real(wp), intent(inout) :: rec_dd(ntens, ntens, n), rec_head(nh, n)     !! records
  integer, intent(inout) :: rec_iter(n)                                   !! records
  integer, intent(out) :: nok, status                                     !! done, status
  real(wp), intent(out) :: info(4)                                        !! details
  call mixed_step(props, ndi, nshr, stress, statev, strain, ddsdde, eps0, eps_end, sig0, sig_end, &
                  ctl, cmat(1:nc, :), g(1:nc), fa, fb, n, tol, maxit, ihead, rec_stress, &
                  rec_strain, rec_dd, rec_head, rec_iter, nok, status, info)
end subroutine hm_mixed_step
