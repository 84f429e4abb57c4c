!> C entry points (bind(C), no hidden string lengths), declared in include/hmicro.h.
!> A thin layer over hm_umat:umat_core and hm_material; no physics, no I/O, no module state:
!> every entry is re-entrant and may be called from several threads at once.
!>
!> hmicro_umat (the full Abaqus argument list with CMNAME as char[80]) stays in umat.f90 next
!> to the Fortran `umat`, as both print the host message through hm_umat:umat_report.

!> Many independent material points updated in one call (strain control), each with its own
!> stress, state and increment; arrays are contiguous, point after point (C row-major
!> [npt][ntens] is the same memory as Fortran (ntens, npt)). Point i is updated exactly as one
!> UMAT call would update it; on failure of point i its stress and state are unchanged,
!> status[i] holds the code and the other points go on. DDSDDE blocks are column-major
!> (Fortran order, as a UMAT fills them) and symmetric only if the model's tangent is.
!> What does not change between the points is done once (the layout and PROPS checks; for the
!> H-model the direction set): hm_umat:umat_core_batch.
subroutine hmicro_update_batch(npt, ntens, nstatv, nprops, stress, statev, ddsdde, dstran, &
                               props, status) bind(C, name='hmicro_update_batch')
  use, intrinsic :: iso_c_binding, only: c_int, c_double
  use hm_umat, only: umat_core_batch
  implicit none
  integer(c_int), value, intent(in) :: npt, ntens, nstatv, nprops
  real(c_double), intent(inout) :: stress(ntens, npt)          !! STRESS per point, tension +
  real(c_double), intent(inout) :: statev(nstatv, npt)         !! STATEV per point
  real(c_double), intent(out) :: ddsdde(ntens, ntens, npt)     !! DDSDDE per point
  real(c_double), intent(in) :: dstran(ntens, npt)             !! DSTRAN per point
  real(c_double), intent(in) :: props(nprops)                  !! PROPS, shared by all points
  integer(c_int), intent(out) :: status(npt)                   !! HM_OK = 0 or HM_ERR_* per point

  if (npt < 1) return
  call umat_core_batch(stress, statev, ddsdde, dstran, props, 3, ntens - 3, status)
end subroutine hmicro_update_batch

!> hmicro_update_batch with each point's sub-increments and message details as well (what
!> hmicro_update returns for it: nsub(npt), info(4, npt), a point's info right after its
!> previous one), so that a host can report a refused point with hmicro_message without
!> calling it again.
subroutine hmicro_update_batch_info(npt, ntens, nstatv, nprops, stress, statev, ddsdde, dstran, &
                                    props, nsub, status, info) &
    bind(C, name='hmicro_update_batch_info')
  use, intrinsic :: iso_c_binding, only: c_int, c_double
  use hm_umat, only: umat_core_batch
  implicit none
  integer(c_int), value, intent(in) :: npt, ntens, nstatv, nprops
  real(c_double), intent(inout) :: stress(ntens, npt)          !! STRESS per point, tension +
  real(c_double), intent(inout) :: statev(nstatv, npt)         !! STATEV per point
  real(c_double), intent(out) :: ddsdde(ntens, ntens, npt)     !! DDSDDE per point
  real(c_double), intent(in) :: dstran(ntens, npt)             !! DSTRAN per point
  real(c_double), intent(in) :: props(nprops)                  !! PROPS, shared by all points
  integer(c_int), intent(out) :: nsub(npt)                     !! sub-increments per point
  integer(c_int), intent(out) :: status(npt)                   !! HM_OK = 0 or HM_ERR_* per point
  real(c_double), intent(out) :: info(4, npt)                  !! message details per point

  if (npt < 1) return
  ! (c_int is the default integer kind here, as hmicro_update_batch takes it: no copies, no
  ! npt-sized temporaries on the stack)
  call umat_core_batch(stress, statev, ddsdde, dstran, props, 3, ntens - 3, status, nsub, info)
end subroutine hmicro_update_batch_info

!> One point with the status and message details returned instead of printed: the
!> building block for hosts that manage cutbacks themselves. nsub and info(4) as in umat_core.
subroutine hmicro_update(ntens, nstatv, nprops, stress, statev, ddsdde, dstran, props, nsub, &
                         status, info) bind(C, name='hmicro_update')
  use, intrinsic :: iso_c_binding, only: c_int, c_double
  use hm_umat, only: umat_core
  implicit none
  integer(c_int), value, intent(in) :: ntens, nstatv, nprops
  real(c_double), intent(inout) :: stress(ntens), statev(nstatv)
  real(c_double), intent(out) :: ddsdde(ntens, ntens)
  real(c_double), intent(in) :: dstran(ntens), props(nprops)
  integer(c_int), intent(out) :: nsub, status
  real(c_double), intent(out) :: info(4)
  integer :: ns, st
  call umat_core(stress, statev, ddsdde, dstran, props, 3, ntens - 3, ns, st, info)
  nsub = int(ns, c_int)
  status = int(st, c_int)
end subroutine hmicro_update

!> Validate PROPS and give the number of state variables (*DEPVAR) they need; 0 on error.
subroutine hmicro_nstatv(props, nprops, nstatv, status) bind(C, name='hmicro_nstatv')
  use, intrinsic :: iso_c_binding, only: c_int, c_double
  use hm_material, only: material_nstatv
  implicit none
  integer(c_int), value, intent(in) :: nprops
  real(c_double), intent(in) :: props(nprops)
  integer(c_int), intent(out) :: nstatv, status
  real(c_double) :: info(4)
  integer :: n, st
  call material_nstatv(props, n, st, info)
  nstatv = int(n, c_int)
  status = int(st, c_int)
end subroutine hmicro_nstatv

!> The message for a status code (from hmicro_update's info, or zeros), NUL-terminated and
!> truncated to buflen - 1 characters.
subroutine hmicro_message(status, info, props, nprops, buf, buflen) bind(C, name='hmicro_message')
  use, intrinsic :: iso_c_binding, only: c_int, c_double, c_char, c_null_char
  use hm_material, only: material_message, HM_MSG_LEN
  implicit none
  integer(c_int), value, intent(in) :: status, nprops, buflen
  real(c_double), intent(in) :: info(4), props(nprops)
  character(kind=c_char), intent(out) :: buf(*)
  character(len=HM_MSG_LEN) :: msg
  integer :: i, n
  if (buflen < 1) return
  msg = material_message(int(status), info, props)
  n = min(len_trim(msg), int(buflen) - 1)
  do i = 1, n
    buf(i) = msg(i:i)
  end do
  buf(n + 1) = c_null_char
end subroutine hmicro_message

!> Short name of a status code ('OK', 'NSTATV', ...) and whether a smaller increment may
!> succeed (1) or not (0); the name is NUL-terminated, at most 24 characters.
subroutine hmicro_status_name(status, buf, buflen, recoverable) bind(C, name='hmicro_status_name')
  use, intrinsic :: iso_c_binding, only: c_int, c_char, c_null_char
  use hm_status, only: hm_status_name, hm_status_recoverable
  implicit none
  integer(c_int), value, intent(in) :: status, buflen
  character(kind=c_char), intent(out) :: buf(*)
  integer(c_int), intent(out) :: recoverable
  character(len=24) :: name
  integer :: i, n
  recoverable = merge(1_c_int, 0_c_int, hm_status_recoverable(int(status)))
  if (buflen < 1) return
  name = hm_status_name(int(status))
  n = min(len_trim(name), int(buflen) - 1)
  do i = 1, n
    buf(i) = name(i:i)
  end do
  buf(n + 1) = c_null_char
end subroutine hmicro_status_name
