!> The f2py layer of the test-only module hmicro._testing, built with the meson option
!> -Dtesting=true (scripts/setup.sh test does): benchmark loops and test hooks that an FE host
!> or a user never needs. No physics here but the speed references of hm_reference.

!> Benchmark of the kernel alone: ncalls UMAT calls, each from the same state (statev0,
!> stress0) with the same increment, timed by system_clock. Returns seconds per call.
subroutine hm_bench(stress0, statev0, dstran, props, ntens, nstatv, nprops, ndi, nshr, ncalls, &
                    seconds, status)
  use hm_kinds, only: wp
  use hm_status, only: HM_OK
  use hm_umat, only: umat_core
  use, intrinsic :: iso_fortran_env, only: int64
  implicit none
  integer, intent(in) :: ntens, nstatv, nprops, ndi, nshr, ncalls
  real(wp), intent(in) :: stress0(ntens), statev0(nstatv), dstran(ntens), props(nprops)
  real(wp), intent(out) :: seconds
  integer, intent(out) :: status
  real(wp) :: stress(ntens), statev(nstatv), dd(ntens, ntens), info(4), acc
  integer(int64) :: t0, t1, rate
  integer :: i, nsub
  acc = 0.0_wp
  status = HM_OK
  call system_clock(t0, rate)
  do i = 1, ncalls
    stress = stress0
    statev = statev0
    call umat_core(stress, statev, dd, dstran, props, ndi, nshr, nsub, status, info)
    if (status /= HM_OK) exit
    acc = acc + dd(1, 1)
  end do
  call system_clock(t1)
  seconds = real(t1 - t0, wp)/real(rate, wp)/real(max(ncalls, 1), wp)
  if (acc /= acc) status = -1
end subroutine hm_bench

!> Benchmark of the kernel along a path: nstretch stretches of nsteps UMAT calls with the same
!> increment, the state (statev, stress) handed from call to call in place as an FE host does;
!> each stretch starts again from (statev0, stress0), copied outside the timed calls. Returns
!> seconds per call.
subroutine hm_bench_path(stress0, statev0, dstran, props, ntens, nstatv, nprops, ndi, nshr, &
                         nsteps, nstretch, seconds, status)
  use hm_kinds, only: wp
  use hm_status, only: HM_OK
  use hm_umat, only: umat_core
  use, intrinsic :: iso_fortran_env, only: int64
  implicit none
  integer, intent(in) :: ntens, nstatv, nprops, ndi, nshr, nsteps, nstretch
  real(wp), intent(in) :: stress0(ntens), statev0(nstatv), dstran(ntens), props(nprops)
  real(wp), intent(out) :: seconds
  integer, intent(out) :: status
  real(wp) :: stress(ntens), statev(nstatv), dd(ntens, ntens), info(4), acc
  integer(int64) :: t0, t1, rate, total
  integer :: i, j, nsub
  acc = 0.0_wp
  status = HM_OK
  total = 0
  call system_clock(count_rate=rate)
  do j = 1, nstretch
    stress = stress0
    statev = statev0
    call system_clock(t0)
    do i = 1, nsteps
      call umat_core(stress, statev, dd, dstran, props, ndi, nshr, nsub, status, info)
      if (status /= HM_OK) exit
      acc = acc + dd(1, 1)
    end do
    call system_clock(t1)
    total = total + (t1 - t0)
    if (status /= HM_OK) exit
  end do
  seconds = real(total, wp)/real(rate, wp)/real(max(nsteps*nstretch, 1), wp)
  if (acc /= acc) status = -1
end subroutine hm_bench_path

!> Test hook: the batch and the scalar hexagon solves on the same inputs (one sub-increment,
!> sensitivities with respect to l1, l2), so that a test can hold them to each other.
!> open1 = 1: the batch's start from alpha_a where contact 1 is open (the renewal update's).
subroutine hm_hex_compare(n, kn, kt, mu, d0, h, en, et, l1o, l2o, c0, s0, t0, rb, rs, okb, oks, &
                          open1)
  use hm_kinds, only: wp
  use hmod_hexagon, only: hex_params, hex_result, hex_solve, hex_solve_batch, expm_small
  implicit none
  integer, intent(in) :: n
  real(wp), intent(in) :: kn, kt, mu, d0, h
  real(wp), intent(in) :: en(n), et(n), l1o(n), l2o(n), c0(n), s0(n), t0(n)
  real(wp), intent(out) :: rb(13, n), rs(13, n)   !! c, s, t, regime, s1, s2, v, ds1(2), ds2(2), dv(2)
  integer, intent(out) :: okb, oks
  integer, intent(in) :: open1
  !f2py integer optional, intent(in) :: open1 = 0
  type(hex_params) :: p
  type(hex_result) :: r
  real(wp) :: l1(n), l2(n), c(n), s(n), t(n), s1(n), s2(n), v(n), ds1(2, n), ds2(2, n), dv(2, n)
  integer :: reg(n), i
  logical :: ok
  p%kn = kn
  p%kt = kt
  p%mu = mu
  p%d0 = d0
  p%h = h
  call hex_solve_batch(p, n, en, et, l1o, l2o, c0, s0, t0, l1, l2, c, s, t, reg, s1, s2, v, &
                       ds1, ds2, dv, ok, open1=open1 == 1)
  okb = merge(1, 0, ok)
  do i = 1, n
    rb(:, i) = [c(i), s(i), t(i), real(reg(i), wp), s1(i), s2(i), v(i), ds1(:, i), ds2(:, i), &
                dv(:, i)]
  end do
  oks = 1
  do i = 1, n
    call hex_solve(p, l1o(i)*expm_small(-en(i)), l2o(i)*expm_small(-et(i)), c0(i), s0(i), t0(i), &
                   r, ok)
    if (.not. ok) oks = 0
    rs(:, i) = [r%c, r%s, r%t, real(r%regime, wp), r%s1, r%s2, r%v, r%ds1(1:2), r%ds2(1:2), &
                r%dv(1:2)]
  end do
end subroutine hm_hex_compare

!> The speed reference of benchmarks/bench_kernel.py: ncalls explicit updates without a tangent
!> (hm_reference), each from the same state with the same increment, with the same copies and
!> sign conversions per call as hm_bench. model: 1 H-model (NTENS 4), 2 microdirectional
!> (NTENS 6). Returns seconds per call; status -1 if the result is not finite.
subroutine hm_bench_reference(model, stress0, statev0, dstran, props, ntens, nstatv, nprops, &
                              ncalls, seconds, status)
  use hm_kinds, only: wp
  use hm_reference, only: hmodel_reference, microdir_reference
  use, intrinsic :: iso_fortran_env, only: int64
  implicit none
  integer, intent(in) :: model, ntens, nstatv, nprops, ncalls
  real(wp), intent(in) :: stress0(ntens), statev0(nstatv), dstran(ntens), props(nprops)
  real(wp), intent(out) :: seconds
  integer, intent(out) :: status
  real(wp) :: stress(ntens), statev(nstatv), acc, sig2(3), sig6(6), d6(6)
  integer(int64) :: t0, t1, rate
  integer :: i
  acc = 0.0_wp
  status = 0
  call system_clock(t0, rate)
  do i = 1, ncalls
    stress = stress0
    statev = statev0
    if (model == 2) then
      d6 = 0.0_wp
      d6(1:ntens) = -dstran
      call microdir_reference(props, d6, statev, sig6)
      stress = -sig6(1:ntens)
    else
      call hmodel_reference(props, -dstran([1, 2, 4]), statev, sig2)
      stress([1, 2, 4]) = -sig2
      stress(3) = -0.5_wp*(sig2(1) + sig2(2))
    end if
    acc = acc + stress(1)
  end do
  call system_clock(t1)
  seconds = real(t1 - t0, wp)/real(rate, wp)/real(max(ncalls, 1), wp)
  if (.not. abs(acc) <= huge(acc)) status = -1
end subroutine hm_bench_reference

!> One reference update (hm_reference) of a state, for a test to hold it near the kernel.
subroutine hm_reference_update(model, stress, statev, dstran, props, ntens, nstatv, nprops)
  use hm_kinds, only: wp
  use hm_reference, only: hmodel_reference, microdir_reference
  implicit none
  integer, intent(in) :: model, ntens, nstatv, nprops
  real(wp), intent(inout) :: stress(ntens), statev(nstatv)
  real(wp), intent(in) :: dstran(ntens), props(nprops)
  real(wp) :: sig2(3), sig6(6), d6(6)
  if (model == 2) then
    d6 = 0.0_wp
    d6(1:ntens) = -dstran
    call microdir_reference(props, d6, statev, sig6)
    stress = -sig6(1:ntens)
  else
    call hmodel_reference(props, -dstran([1, 2, 4]), statev, sig2)
    stress([1, 2, 4]) = -sig2
    stress(3) = -0.5_wp*(sig2(1) + sig2(2))
  end if
end subroutine hm_reference_update

!> Benchmark of the C entries on npt copies of one point (hm_testing:bench_batch): mode 0,
!> npt hmicro_update calls; mode 1, one hmicro_update_batch call. Seconds per point.
subroutine hm_bench_batch(stress0, statev0, dstran, props, ntens, nstatv, nprops, npt, ncalls, &
                          mode, seconds, status)
  use hm_kinds, only: wp
  use hm_testing, only: bench_batch
  implicit none
  integer, intent(in) :: ntens, nstatv, nprops, npt, ncalls, mode
  real(wp), intent(in) :: stress0(ntens), statev0(nstatv), dstran(ntens), props(nprops)
  real(wp), intent(out) :: seconds
  integer, intent(out) :: status
  call bench_batch(stress0, statev0, dstran, props, npt, ncalls, mode, seconds, status)
end subroutine hm_bench_batch

!> Benchmark of the C entries on npt points of their own (hm_testing:bench_points): mode 0,
!> npt hmicro_update calls; mode 1, one hmicro_update_batch call; mode 2, the H-model's update
!> alone (hm_testing:core_points). Seconds per point.
subroutine hm_bench_points(stress0, statev0, dstran, props, ntens, nstatv, nprops, npt, ncalls, &
                           mode, seconds, status)
  use hm_kinds, only: wp
  use hm_testing, only: bench_points
  implicit none
  integer, intent(in) :: ntens, nstatv, nprops, npt, ncalls, mode
  real(wp), intent(in) :: stress0(ntens, npt), statev0(nstatv, npt), dstran(ntens, npt)
  real(wp), intent(in) :: props(nprops)
  real(wp), intent(out) :: seconds
  integer, intent(out) :: status
  call bench_points(stress0, statev0, dstran, props, ncalls, mode, seconds, status)
end subroutine hm_bench_points

!> The H-model's update alone on npt points (hm_testing:core_points, the floor of
!> benchmarks/bench_batch.py), for a test to hold its STATEV to that of single calls.
subroutine hm_core_points(props, statev, dstran, nprops, nstatv, ntens, npt, sig, dd, status)
  use hm_kinds, only: wp
  use hm_testing, only: core_points
  implicit none
  integer, intent(in) :: nprops, nstatv, ntens, npt
  real(wp), intent(in) :: props(nprops), dstran(ntens, npt)
  real(wp), intent(inout) :: statev(nstatv, npt)
  real(wp), intent(out) :: sig(3, npt), dd(3, 3, npt)
  integer, intent(out) :: status
  call core_points(props, statev, dstran, sig, dd, status)
end subroutine hm_core_points

!> The same points through one hmicro_update_batch call and through single hmicro_update calls
!> (hm_testing:batch_compare), for a test to hold them bit for bit.
subroutine hm_batch_compare(stress, statev, dstran, props, ntens, nstatv, nprops, npt, bst, bsv, &
                            bdd, bstat, sst, ssv, sdd, sstat, bad)
  use hm_kinds, only: wp
  use hm_testing, only: batch_compare
  implicit none
  integer, intent(in) :: ntens, nstatv, nprops, npt
  real(wp), intent(in) :: stress(ntens, npt), statev(nstatv, npt), dstran(ntens, npt)
  real(wp), intent(in) :: props(nprops)
  real(wp), intent(out) :: bst(ntens, npt), bsv(nstatv, npt), bdd(ntens, ntens, npt)
  real(wp), intent(out) :: sst(ntens, npt), ssv(nstatv, npt), sdd(ntens, ntens, npt)
  integer, intent(out) :: bstat(npt), sstat(npt)
  integer, intent(out) :: bad    !! 0: hmicro_update_batch_info as the batch and single calls
  call batch_compare(stress, statev, dstran, props, bst, bsv, bdd, bstat, sst, ssv, sdd, sstat, &
                     bad)
end subroutine hm_batch_compare
