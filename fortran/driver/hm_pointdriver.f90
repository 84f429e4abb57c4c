!> Material-point driver numerics (not physics): the increments of one mixed-control step,
!> solved by Newton iterations on the kernel's consistent tangent. Called by the Python
!> driver (hmicro.driver), which keeps the steps, the cutbacks and the records; here only the
!> inner loop, so that a lab test costs little more than its UMAT calls.
!>
!> In each increment every Voigt component is strain-controlled (E), stress-controlled (S)
!> or free (F), the free ones fixed by linear constraints on the step's accumulated strain,
!> C (eps - eps0) = f g (isochoric, proportional). Targets move linearly with the step
!> fraction f. Conventions are the UMAT's (tension positive).
module hm_pointdriver
  use hm_kinds, only: wp, finite
  use hm_status, only: HM_OK
  use hm_umat, only: umat_core
  implicit none
  private

  integer, parameter, public :: CTL_E = 0, CTL_S = 1, CTL_F = 2
  integer, parameter, public :: DRV_NO_CONVERGENCE = 101   !! Newton did not converge
  integer, parameter, public :: DRV_SINGULAR = 102         !! singular stress-control tangent
  integer, parameter, public :: DRV_BAD_SYSTEM = 103       !! free components /= constraints

  public :: mixed_step

contains

  !> n equal increments from step fraction fa to fb. On return nok increments are done and
  !> recorded; if nok < n, status says why increment nok + 1 failed (a kernel status, or
  !> DRV_*), and the state is that after increment nok. Only the records 1 .. nok are written
  !> (the caller's arrays, e.g. views of its record rows: no copy, nothing cleared).
  !> rec_dd(:, :, j) holds the transpose of increment j's DDSDDE, so that a row-major
  !> (n, ntens, ntens) array of the caller holds the matrices themselves.
  !>
  !> The state after the last converged increment and the Newton trials of the next one live
  !> in two columns of a work array whose roles swap when an increment converges: one copy of
  !> STATEV per kernel call (the kernel updates its STATEV in place), none to commit one.
  pure subroutine mixed_step(props, ndi, nshr, stress, statev, strain, ddsdde, eps0, eps_end, &
                             sig0, sig_end, ctl, cmat, g, fa, fb, n, tol, maxit, ihead, &
                             rec_stress, rec_strain, rec_dd, rec_head, rec_iter, nok, status, info)
    real(wp), intent(in) :: props(:)                !! PROPS
    integer, intent(in) :: ndi, nshr                !! UMAT layout
    real(wp), intent(inout) :: stress(:)            !! stress (tension positive)
    real(wp), intent(inout) :: statev(:)            !! state variables
    real(wp), intent(inout) :: strain(:)            !! accumulated strain (engineering shear)
    real(wp), intent(inout) :: ddsdde(:, :)         !! last tangent (the predictor uses it)
    real(wp), intent(in) :: eps0(:), eps_end(:)     !! strain at the step's start and end
    real(wp), intent(in) :: sig0(:), sig_end(:)     !! stress at the step's start and end
    integer, intent(in) :: ctl(:)                   !! CTL_E, CTL_S or CTL_F per component
    real(wp), intent(in) :: cmat(:, :)              !! constraints C (nc x ntens)
    real(wp), intent(in) :: g(:)                    !! constraint right-hand side at f = 1
    real(wp), intent(in) :: fa, fb                  !! step fractions covered
    integer, intent(in) :: n                        !! number of increments
    real(wp), intent(in) :: tol                     !! stress tolerance (absolute)
    integer, intent(in) :: maxit                    !! Newton iterations at most
    integer, intent(in) :: ihead(:)                 !! STATEV indices recorded per increment
    real(wp), intent(inout) :: rec_stress(:, :), rec_strain(:, :)  !! (ntens, n)
    real(wp), intent(inout) :: rec_dd(:, :, :)      !! (ntens, ntens, n), DDSDDE transposed
    real(wp), intent(inout) :: rec_head(:, :)       !! STATEV(ihead) after each increment
    integer, intent(inout) :: rec_iter(:)           !! Newton iterations per increment
    integer, intent(out) :: nok                     !! increments done
    integer, intent(out) :: status                  !! HM_OK, a kernel status or DRV_*
    real(wp), intent(out) :: info(4)                !! details (kernel message, residual)
    integer :: nt, nc, ns, nu, j, it, i, k, nsub, iu(size(ctl)), is(size(ctl)), ie(size(ctl))
    integer :: ne, cur
    real(wp) :: f, deps(size(ctl)), s(size(ctl)), dd(size(ctl), size(ctl))
    real(wp) :: sigt(size(ctl)), gt(size(g)), jac(size(ctl), size(ctl)), rhs(size(ctl))
    real(wp) :: res
    real(wp), allocatable :: sv(:, :)
    logical :: ok

    nt = size(ctl)
    nc = size(g)
    ns = 0
    nu = 0
    ne = 0
    do i = 1, nt
      select case (ctl(i))
      case (CTL_S)
        ns = ns + 1
        is(ns) = i
        nu = nu + 1
        iu(nu) = i
      case (CTL_E)
        ne = ne + 1
        ie(ne) = i
      end select
    end do
    do i = 1, nt
      if (ctl(i) == CTL_F) then
        nu = nu + 1
        iu(nu) = i
      end if
    end do
    nok = 0
    status = HM_OK
    info = 0.0_wp
    if (nu - ns /= nc .or. size(cmat, 1) /= nc .or. size(cmat, 2) /= nt) then
      status = DRV_BAD_SYSTEM
      info(1:2) = [real(nu - ns, wp), real(nc, wp)]
      return
    end if
    if (n < 1) return
    ! sv(:, cur): the state after the last converged increment; sv(:, 3 - cur): the trials
    allocate(sv(size(statev), 2))
    cur = 1
    sv(:, cur) = statev

    increments: do j = 1, n
      f = fa + (fb - fa)*real(j, wp)/real(n, wp)
      deps = 0.0_wp
      do k = 1, ne
        i = ie(k)
        deps(i) = eps0(i) + f*(eps_end(i) - eps0(i)) - strain(i)
      end do
      do k = 1, ns
        i = is(k)
        sigt(k) = sig0(i) + f*(sig_end(i) - sig0(i))
      end do
      if (nc > 0) gt = f*g - matmul(cmat, strain - eps0)
      ! predictor with the last tangent: stress rows dd(S, U), constraint rows C(:, U)
      if (nu > 0) then
        do k = 1, ns
          jac(k, 1:nu) = ddsdde(is(k), iu(1:nu))
          rhs(k) = sigt(k) - stress(is(k)) - dot_product(ddsdde(is(k), ie(1:ne)), deps(ie(1:ne)))
        end do
        do k = 1, nc
          jac(ns + k, 1:nu) = cmat(k, iu(1:nu))
          rhs(ns + k) = gt(k) - dot_product(cmat(k, ie(1:ne)), deps(ie(1:ne)))
        end do
        call solve_small(nu, jac, rhs, ok)
        if (.not. ok .or. .not. all(finite(rhs(1:nu)))) rhs(1:nu) = 0.0_wp
        deps(iu(1:nu)) = rhs(1:nu)
      end if

      do it = 1, max(1, maxit)
        if (.not. all(finite(deps))) then
          status = DRV_SINGULAR
          exit increments
        end if
        s = stress
        sv(:, 3 - cur) = sv(:, cur)
        call umat_core(s, sv(:, 3 - cur), dd, deps, props, ndi, nshr, nsub, status, info)
        if (status /= HM_OK) exit increments
        res = 0.0_wp
        do k = 1, ns
          rhs(k) = s(is(k)) - sigt(k)
          res = max(res, abs(rhs(k)))
        end do
        if (res <= tol) exit
        if (it >= maxit) then   ! (maxit <= 0 too: one evaluation, never "converged" unless it is)
          status = DRV_NO_CONVERGENCE
          info(1:2) = [res, tol]
          exit increments
        end if
        do k = 1, ns
          jac(k, 1:nu) = dd(is(k), iu(1:nu))
        end do
        do k = 1, nc
          jac(ns + k, 1:nu) = cmat(k, iu(1:nu))
          rhs(ns + k) = dot_product(cmat(k, :), deps) - gt(k)
        end do
        call solve_small(nu, jac, rhs, ok)
        if (.not. ok) then
          status = DRV_SINGULAR
          exit increments
        end if
        deps(iu(1:nu)) = deps(iu(1:nu)) - rhs(1:nu)
      end do

      cur = 3 - cur                 ! the converged trial is the new state
      stress = s
      strain = strain + deps
      ddsdde = dd
      nok = j
      rec_stress(:, j) = stress
      rec_strain(:, j) = strain
      rec_dd(:, :, j) = transpose(dd)
      rec_head(:, j) = sv(ihead, cur)
      rec_iter(j) = it
    end do increments
    statev = sv(:, cur)
  end subroutine mixed_step

  !> Solve the m x m system a x = b in place (b <- x) by Gaussian elimination with partial
  !> pivoting; ok is false for a singular matrix.
  pure subroutine solve_small(m, a, b, ok)
    integer, intent(in) :: m
    real(wp), intent(inout) :: a(:, :), b(:)
    logical, intent(out) :: ok
    integer :: i, k, p
    real(wp) :: t, row(size(a, 2))
    ok = .true.
    do k = 1, m
      p = k - 1 + maxloc(abs(a(k:m, k)), dim=1)
      if (.not. abs(a(p, k)) > 0.0_wp) then
        ok = .false.
        return
      end if
      if (p /= k) then
        row(1:m) = a(k, 1:m)
        a(k, 1:m) = a(p, 1:m)
        a(p, 1:m) = row(1:m)
        t = b(k)
        b(k) = b(p)
        b(p) = t
      end if
      do i = k + 1, m
        t = a(i, k)/a(k, k)
        a(i, k:m) = a(i, k:m) - t*a(k, k:m)
        b(i) = b(i) - t*b(k)
      end do
    end do
    do k = m, 1, -1
      b(k) = (b(k) - dot_product(a(k, k + 1:m), b(k + 1:m)))/a(k, k)
    end do
  end subroutine solve_small

end module hm_pointdriver
