!> Test-only building blocks of hmicro._testing (meson option -Dtesting=true), kept out of the
!> f2py-parsed layer: timing loops over the C entries, and the H-model's update alone on many
!> points (core_points: the floor of a batch entry whose points are bit-identical to single
!> calls).
module hm_testing
  use, intrinsic :: iso_c_binding, only: c_int, c_double
  use, intrinsic :: iso_fortran_env, only: int64
  use hmod_props, only: hmod_params, hmod_params_from_props
  use hmod_state, only: hmod_nstatv
  use hmod_physics, only: hmodel_update_dirs
  use hm_circle, only: circle_directions
  implicit none
  private

  public :: bench_batch, bench_points, batch_compare, core_points

  !> The C entries the hooks call (include/hmicro.h), declared once for the module.
  interface
    subroutine hmicro_update_batch_info(npt, ntens, nstatv, nprops, stress, statev, ddsdde, &
                                        dstran, props, nsub, status, info) &
        bind(C, name='hmicro_update_batch_info')
      import :: c_int, c_double
      implicit none
      integer(c_int), value, intent(in) :: npt, ntens, nstatv, nprops
      real(c_double), intent(inout) :: stress(ntens, npt), statev(nstatv, npt)
      real(c_double), intent(out) :: ddsdde(ntens, ntens, npt)
      real(c_double), intent(in) :: dstran(ntens, npt), props(nprops)
      integer(c_int), intent(out) :: nsub(npt), status(npt)
      real(c_double), intent(out) :: info(4, npt)
    end subroutine hmicro_update_batch_info
    subroutine hmicro_update_batch(npt, ntens, nstatv, nprops, stress, statev, ddsdde, dstran, &
                                   props, status) bind(C, name='hmicro_update_batch')
      import :: c_int, c_double
      implicit none
      integer(c_int), value, intent(in) :: npt, ntens, nstatv, nprops
      real(c_double), intent(inout) :: stress(ntens, npt), statev(nstatv, npt)
      real(c_double), intent(out) :: ddsdde(ntens, ntens, npt)
      real(c_double), intent(in) :: dstran(ntens, npt), props(nprops)
      integer(c_int), intent(out) :: status(npt)
    end subroutine hmicro_update_batch
    subroutine hmicro_update(ntens, nstatv, nprops, stress, statev, ddsdde, dstran, props, nsub, &
                             status, info) bind(C, name='hmicro_update')
      import :: c_int, c_double
      implicit none
      integer(c_int), value, intent(in) :: ntens, nstatv, nprops
      real(c_double), intent(inout) :: stress(ntens), statev(nstatv)
      real(c_double), intent(out) :: ddsdde(ntens, ntens)
      real(c_double), intent(in) :: dstran(ntens), props(nprops)
      integer(c_int), intent(out) :: nsub, status
      real(c_double), intent(out) :: info(4)
    end subroutine hmicro_update
  end interface

contains

  !> Benchmark of the C entries on npt copies of one point: mode 0, npt hmicro_update calls;
  !> mode 1, one hmicro_update_batch call of npt points. Repeated ncalls times from the same
  !> state and increment (the copies are made outside the timed region). Seconds per point.
  subroutine bench_batch(stress0, statev0, dstran, props, npt, ncalls, mode, seconds, status)
    integer, intent(in) :: npt, ncalls, mode              !! points, repetitions, entry used
    real(c_double), intent(in) :: stress0(:), statev0(:), dstran(:), props(:)  !! one point
    real(c_double), intent(out) :: seconds                !! seconds per point
    integer, intent(out) :: status                        !! 0, or a status code met
    integer :: ntens, nstatv, nprops
    real(c_double), allocatable :: st(:, :), sv(:, :), dd(:, :, :), de(:, :)
    integer(c_int), allocatable :: ist(:)
    real(c_double) :: info(4)
    integer(c_int) :: nsub, s1
    integer(int64) :: t0, t1, rate, total
    integer :: i, j
    ntens = size(stress0)
    nstatv = size(statev0)
    nprops = size(props)
    allocate (st(ntens, npt), sv(nstatv, npt), dd(ntens, ntens, npt), de(ntens, npt), ist(npt))
    status = 0
    total = 0
    do j = 1, npt
      de(:, j) = dstran
    end do
    do i = 1, ncalls
      do j = 1, npt
        st(:, j) = stress0
        sv(:, j) = statev0
      end do
      call system_clock(t0, rate)
      if (mode == 1) then
        call hmicro_update_batch(int(npt, c_int), int(ntens, c_int), int(nstatv, c_int), &
                                 int(nprops, c_int), st, sv, dd, de, props, ist)
        if (any(ist /= 0)) status = int(maxval(abs(ist)))
      else
        do j = 1, npt
          call hmicro_update(int(ntens, c_int), int(nstatv, c_int), int(nprops, c_int), st(:, j), &
                             sv(:, j), dd(:, :, j), de(:, j), props, nsub, s1, info)
          if (s1 /= 0) status = int(s1)
        end do
      end if
      call system_clock(t1)
      total = total + (t1 - t0)
    end do
    seconds = real(total, c_double)/real(rate, c_double)/real(max(ncalls*npt, 1), c_double)
  end subroutine bench_batch

  !> bench_batch on npt points of their own: stress0(:, j), statev0(:, j), increment dstran(:, j).
  !> Mode 0, npt hmicro_update calls; mode 1, one hmicro_update_batch call; mode 2 (the H-model
  !> without renewal only), core_points: the update alone. Repeated ncalls times from the same
  !> states (copied outside the timed region). Seconds per point.
  subroutine bench_points(stress0, statev0, dstran, props, ncalls, mode, seconds, status)
    real(c_double), intent(in) :: stress0(:, :), statev0(:, :), dstran(:, :)  !! points
    real(c_double), intent(in) :: props(:)               !! PROPS
    integer, intent(in) :: ncalls, mode                  !! repetitions, entry used
    real(c_double), intent(out) :: seconds               !! seconds per point
    integer, intent(out) :: status                       !! 0, or a status code met
    real(c_double), allocatable :: st(:, :), sv(:, :), dd(:, :, :), sg(:, :), dq(:, :, :)
    integer(c_int), allocatable :: ist(:)
    real(c_double) :: info(4)
    integer(c_int) :: nsub, s1
    integer(int64) :: t0, t1, rate, total
    integer :: i, j, npt, ntens, nstatv, s2
    ntens = size(stress0, 1)
    npt = size(stress0, 2)
    nstatv = size(statev0, 1)
    allocate (st(ntens, npt), sv(nstatv, npt), dd(ntens, ntens, npt), ist(npt), sg(3, npt), &
              dq(3, 3, npt))
    status = 0
    total = 0
    rate = 1
    do i = 1, ncalls
      st = stress0
      sv = statev0
      call system_clock(t0, rate)
      if (mode == 1) then
        call hmicro_update_batch(int(npt, c_int), int(ntens, c_int), int(nstatv, c_int), &
                                 int(size(props), c_int), st, sv, dd, dstran, props, ist)
        if (any(ist /= 0)) status = int(maxval(abs(ist)))
      else if (mode == 2) then
        call core_points(props, sv, dstran, sg, dq, s2)
        if (s2 /= 0) status = s2
      else
        do j = 1, npt
          call hmicro_update(int(ntens, c_int), int(nstatv, c_int), int(size(props), c_int), &
                             st(:, j), sv(:, j), dd(:, :, j), dstran(:, j), props, nsub, s1, info)
          if (s1 /= 0) status = int(s1)
        end do
      end if
      call system_clock(t1)
      total = total + (t1 - t0)
    end do
    seconds = real(total, c_double)/real(rate, c_double)/real(max(ncalls*npt, 1), c_double)
  end subroutine bench_points

  !> The same npt points (stress(:, j), statev(:, j), increment dstran(:, j)) updated by one
  !> hmicro_update_batch call and by npt hmicro_update calls: results b* and s*; then by one
  !> hmicro_update_batch_info call: its results must equal the batch's, and its nsub and
  !> info those of the single calls (bad = 0, else the first point that differs).
  subroutine batch_compare(stress, statev, dstran, props, bst, bsv, bdd, bstat, sst, ssv, sdd, &
                           sstat, bad)
    real(c_double), intent(in) :: stress(:, :), statev(:, :)   !! points (ntens, npt), (nstatv, npt)
    real(c_double), intent(in) :: dstran(:, :), props(:)       !! increments, PROPS
    real(c_double), intent(out) :: bst(:, :), bsv(:, :), bdd(:, :, :), sst(:, :), ssv(:, :), sdd(:, :, :)
    integer, intent(out) :: bstat(:), sstat(:)                 !! status per point
    integer, intent(out) :: bad                                !! 0, or the first point whose
                                                               !! batch_info results differ
    integer(c_int) :: ist(size(stress, 2)), nsub, s1, ins(size(stress, 2)), jst(size(stress, 2))
    real(c_double) :: info(4), binfo(4, size(stress, 2))
    real(c_double) :: cst(size(stress, 1), size(stress, 2)), csv(size(statev, 1), size(stress, 2))
    real(c_double) :: cdd(size(stress, 1), size(stress, 1), size(stress, 2))
    integer :: j, npt, ntens, nstatv
    ntens = size(stress, 1)
    npt = size(stress, 2)
    nstatv = size(statev, 1)
    bst = stress
    bsv = statev
    call hmicro_update_batch(int(npt, c_int), int(ntens, c_int), int(nstatv, c_int), &
                             int(size(props), c_int), bst, bsv, bdd, dstran, props, ist)
    bstat = ist
    sst = stress
    ssv = statev
    cst = stress
    csv = statev
    call hmicro_update_batch_info(int(npt, c_int), int(ntens, c_int), int(nstatv, c_int), &
                                  int(size(props), c_int), cst, csv, cdd, dstran, props, ins, &
                                  jst, binfo)
    bad = 0
    do j = 1, npt
      call hmicro_update(int(ntens, c_int), int(nstatv, c_int), int(size(props), c_int), &
                         sst(:, j), ssv(:, j), sdd(:, :, j), dstran(:, j), props, nsub, s1, info)
      sstat(j) = s1
      if (bad == 0) then
        ! (bit for bit: transfer to integers, so that NaN == NaN and -0 /= +0)
        if (jst(j) /= s1 .or. ins(j) /= nsub .or. &
            any(transfer(binfo(:, j), 1_int64, 4) /= transfer(info, 1_int64, 4)) .or. &
            any(transfer(cst(:, j), 1_int64, ntens) /= transfer(bst(:, j), 1_int64, ntens)) .or. &
            any(transfer(csv(:, j), 1_int64, nstatv) /= transfer(bsv(:, j), 1_int64, nstatv)) .or. &
            any(transfer(cdd(:, :, j), 1_int64, ntens*ntens) /= &
                transfer(bdd(:, :, j), 1_int64, ntens*ntens))) bad = j
      end if
    end do
  end subroutine batch_compare

  !> The H-model's update alone (MODEL = 1 without renewal), point after point on the columns
  !> of statev: PROPS read and the direction set made once, then for each point only
  !> hmod_physics:hmodel_update_dirs on its in-plane increment, as hmicro_update and
  !> hmicro_update_batch call it for a point in a sound state, its STATEV updated in place. Left
  !> out: the layout, increment and state checks, the first call, the sign conversions of the
  !> stress and the 6x6 tangent. So the new STATEV is bit for bit that of a single call (a
  !> test), and the time is the floor of any batch entry whose points are bit-identical to
  !> single calls and which keeps the update itself (benchmarks/bench_batch.py).
  subroutine core_points(props, statev, dstran, sig, dd, status)
    real(c_double), intent(in) :: props(:)            !! PROPS of the H-model, NCOH = 1
    real(c_double), intent(inout) :: statev(:, :)     !! STATEV (NSTATV, npt), of sound states
    real(c_double), intent(in) :: dstran(:, :)        !! DSTRAN (NTENS = 4 or 6, npt), tension +
    real(c_double), intent(out) :: sig(:, :)          !! new stress (11, 22, 12; 3, npt), compr. +
    real(c_double), intent(out) :: dd(:, :, :)        !! in-plane tangent (3, 3, npt)
    integer, intent(out) :: status  !! 0; -1: not the H-model without renewal; else a code met
    type(hmod_params) :: par
    real(c_double), allocatable :: pnw(:, :)
    real(c_double) :: d2(3), info(4)
    integer :: j, st, bad, need
    call hmod_params_from_props(props, par, st, bad)
    status = -1
    if (st /= 0 .or. par%ncoh /= 1) return
    need = hmod_nstatv(par%ndir, par%ncoh)
    if (size(statev, 1) < need) return
    status = 0
    allocate (pnw(par%ndir, 4))
    call circle_directions(par%ndir, pnw(:, 1:3), pnw(:, 4))
    do j = 1, size(statev, 2)
      d2 = -dstran([1, 2, 4], j)
      call hmodel_update_dirs(par, pnw(:, 1:3), pnw(:, 4), d2, statev(1:need, j), sig(:, j), &
                              dd(:, :, j), st, info)
      if (st /= 0) status = st
    end do
  end subroutine core_points

end module hm_testing
