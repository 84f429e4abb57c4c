!> Test-only building blocks of hmicro._testing (meson option -Dtesting=true), kept out of the
!> f2py-parsed layer: a timing loop over the C entries.
module hm_testing
  use, intrinsic :: iso_c_binding, only: c_int, c_double
  use, intrinsic :: iso_fortran_env, only: int64
  implicit none
  private

  public :: bench_batch, bench_points, batch_compare

contains

  !> Benchmark of the C entries on npt copies of one point: mode 0, npt hmicro_update calls;
  !> mode 1, one hmicro_update_batch call of npt points. Repeated ncalls times from the same
  !> state and increment (the copies are made outside the timed region). Seconds per point.
  subroutine bench_batch(stress0, statev0, dstran, props, npt, ncalls, mode, seconds, status)
    interface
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
  !> Mode 0, npt hmicro_update calls; mode 1, one hmicro_update_batch call. Repeated ncalls
  !> times from the same states (copied outside the timed region). Seconds per point.
  subroutine bench_points(stress0, statev0, dstran, props, ncalls, mode, seconds, status)
    interface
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
    real(c_double), intent(in) :: stress0(:, :), statev0(:, :), dstran(:, :)  !! points
    real(c_double), intent(in) :: props(:)               !! PROPS
    integer, intent(in) :: ncalls, mode                  !! repetitions, entry used
    real(c_double), intent(out) :: seconds               !! seconds per point
    integer, intent(out) :: status                       !! 0, or a status code met
    real(c_double), allocatable :: st(:, :), sv(:, :), dd(:, :, :)
    integer(c_int), allocatable :: ist(:)
    real(c_double) :: info(4)
    integer(c_int) :: nsub, s1
    integer(int64) :: t0, t1, rate, total
    integer :: i, j, npt, ntens, nstatv
    ntens = size(stress0, 1)
    npt = size(stress0, 2)
    nstatv = size(statev0, 1)
    allocate (st(ntens, npt), sv(nstatv, npt), dd(ntens, ntens, npt), ist(npt))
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
  !> hmicro_update_batch call and by npt hmicro_update calls: results b* and s*.
  subroutine batch_compare(stress, statev, dstran, props, bst, bsv, bdd, bstat, sst, ssv, sdd, &
                           sstat)
    interface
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
    real(c_double), intent(in) :: stress(:, :), statev(:, :)   !! points (ntens, npt), (nstatv, npt)
    real(c_double), intent(in) :: dstran(:, :), props(:)       !! increments, PROPS
    real(c_double), intent(out) :: bst(:, :), bsv(:, :), bdd(:, :, :), sst(:, :), ssv(:, :), sdd(:, :, :)
    integer, intent(out) :: bstat(:), sstat(:)                 !! status per point
    integer(c_int) :: ist(size(stress, 2)), nsub, s1
    real(c_double) :: info(4)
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
    do j = 1, npt
      call hmicro_update(int(ntens, c_int), int(nstatv, c_int), int(size(props), c_int), &
                         sst(:, j), ssv(:, j), sdd(:, :, j), dstran(:, j), props, nsub, s1, info)
      sstat(j) = s1
    end do
  end subroutine batch_compare

end module hm_testing
