!> One hexagon of the H-microdirectional model (paper section 3.1, Figs 6-7): its finite
!> incremental response to prescribed lengths l1, l2, with the sensitivities needed for the
!> consistent tangent. Pure, scalar, no state of its own.
!>
!> Geometry and unknowns. Grains 1 and 4 lie on the axis n, grains 2, 3, 5, 6 on the sides;
!> four inclined branches of length d1 make the opening angle alpha with n, two side branches
!> of length d2 are parallel to n:
!>     l1 = d2 + 2 d1 cos(alpha)     (Eq. 15)        l2 = 2 d1 sin(alpha)     (Eq. 16)
!> so that for given l1, l2 the angle alpha alone fixes the hexagon:
!>     d1(alpha) = l2 / (2 sin alpha),   d2(alpha) = l1 - 2 d1 cos(alpha).
!>
!> Contact law (compression positive, Eqs 17-19). Overlaps are tracked exactly:
!>     N1 = kn (2 rg - d1),  N2 = kn (2 rg - d2)   (compression only: a contact with d > 2 rg
!> is open and carries nothing), which integrates dN = -kn dd of Eqs 17-18 without drift.
!> Tangential force of contact 1, backward-Euler return mapping of Eq. 19 (du_t = d1 dalpha,
!> Eq. 12), with the Coulomb limit on the end-of-step normal force (the sign typo of Eq. 19
!> corrected as in Appendix A6):
!>     T_trial = T_old + kt d1 (alpha - alpha_old);  T1 = T_trial if |T_trial| <= tan(phi_g) N1,
!>     else T1 = xi tan(phi_g) N1 with xi = sign(T_trial).
!> No tension: the side-force limit [choice; the paper is silent]. Along t, grain 2 is held by
!> contact 1 and by the external force F2 = N1 sin(alpha) - T1 cos(alpha) of the surrounding
!> material, which pushes it inward; contacts with the surroundings are compression-only, so
!> F2 >= 0: the hexagon cannot hold a tensile side force. For alpha < 90 deg this bounds T1 by
!> N1 tan(alpha), which is tighter than Coulomb exactly where alpha < phi_g. So contact 1 also
!> slides when the trial would make F2 < 0 while tan(alpha) < tan(phi_g):
!>     T1 = N1 tan(alpha)  (F2 = 0, s2 = 0: the side grains lose their lateral confinement)
!>     if T_trial cos(alpha) > N1 sin(alpha) and sin(alpha) < tan(phi_g) |cos(alpha)|,
!> i.e. T1 <= N1 min(tan(phi_g), tan(alpha)) and T1 >= -tan(phi_g) N1 for alpha < 90 deg (for
!> alpha > 90 deg the same F2 >= 0 bounds T1 from below by N1 tan(alpha) < 0, where that is
!> above -tan(phi_g) N1). T1 stays continuous across every limit (no force jump), and with
!> N2 >= 0 (s1 >= 0) every hexagon's stress is positive semi-definite, so the Love average
!> (Eq. 21) is never tensile. Such a hexagon reports REGIME_SLIP_POS (REGIME_SLIP_NEG above
!> 90 deg): it slides. hex_solve implements the limit; hex_solve_batch hands it every hexagon
!> whose angle is near or below phi_g (within the 0.05 rad its fast path can move). With
!> alpha > phi_g (Table 2: 42.8 > 20 deg) the limit never binds and the results are bit for
!> bit those of the Coulomb law alone. In the implicit-function derivatives the limit
!> N1 tan(alpha) depends on alpha: d(N1 tan a)/da = dN1/da tan a + N1/cos^2 a, and at fixed
!> alpha d(N1 tan a)/dz = tan a dN1/dz.
!> The incremental system of Eq. 20 is the linearisation of these relations; here they are
!> solved exactly at the end of each sub-increment, so equilibrium never drifts.
!>
!> Equilibrium of grain 2 along n (Eq. 14) is the single remaining equation:
!>     f(alpha) = N2 - N1 cos(alpha) - T1 sin(alpha) = 0.
!> While both contacts are closed f decreases strictly with alpha; where contact 1 is open
!> (alpha <= alpha_a, d1 >= 2 rg) f = N2 > 0; where contact 2 is open (alpha >= alpha_b,
!> d2 >= 2 rg) f = -N1 cos(alpha) - T1 sin(alpha), negative since |T1| <= tan(phi_g) N1,
!> unless alpha > 90 deg - phi_g (below). Hence:
!>  * if l2^2 + (l1 - 2 rg)^2 >= (4 rg)^2 then alpha_b <= alpha_a: the hexagon can take any
!>    alpha in [alpha_b, alpha_a] with no force (a mechanism, "open hexagon"). [choice] The
!>    grains move least: alpha = the point of that interval nearest to alpha_old.
!>  * otherwise, if f(alpha_b) <= 0, the root is unique, inside (alpha_a, alpha_b] with both
!>    contacts closed; it is found by safeguarded Newton iterations on delta = alpha - alpha_old.
!>  * Contact 2 opens [choice; the paper is silent]: f(alpha_b) > 0, i.e. T1 < -N1 cot(alpha)
!>    where contact 2 just touches, is possible only where alpha > 90 deg - phi_g (never with
!>    Table 2). Then Eq. 14 has no root with both contacts closed: contact 2 opens (N2 = 0,
!>    compression only) and the root lies in (alpha_b, alpha_c), alpha_c = 180 deg - alpha_a
!>    where contact 1 opens again, with T1 from the same contact law:
!>        N1 cos(alpha) + T1 sin(alpha) = 0   (s1 = 0; F2 = N1/sin(alpha) > 0, s2 > 0).
!>    There f = -sin(alpha) (T1 + N1 cot(alpha)) changes sign once: T1 + N1 cot(alpha) grows
!>    with alpha while contact 1 sticks (kt d1 + kn d1 cot^2 - N1/sin^2 > 0 unless kt/kn and
!>    cot^2 are both below the overlap ratio, within a fraction of a degree of 90 deg) and
!>    stays negative while it slides at -tan(phi_g) N1; if it never changes sign before alpha_c
!>    (kt too small) the hexagon ends at alpha_c with no force. T1 and the stress are
!>    continuous across alpha_b. Such a hexagon carries force and reports the regime of
!>    contact 1, not REGIME_OPEN (hex_regime: open only where N1 = 0). hex_solve
!>    tests cot(alpha_b) = (l1 - 2 rg)/l2 < tan(phi_g) (one compare), then f(alpha_b), and hands
!>    the case to hex_solve_open2: a separate routine, so that the code generated for the
!>    closed root (and every Table-2 result, bit for bit) does not change. hex_solve_batch needs
!>    nothing: it accepts only roots with d2 < 2 rg, where f is unchanged, and there is none in
!>    this case (f > 0 at every closed angle); such hexagons go to hex_solve.
!> Love formula for the hexagon (Eqs 22-23), written with the external forces 2 N2 on the
!> axis grains and F2 = N1 sin(alpha) - T1 cos(alpha) on each side grain:
!>     v s1 = 2 N2 l1,   v s2 = 2 F2 l2,   v = h l2 (l1 + d2) / 2  (branch-hexagon area times h).
module hmod_hexagon
  use hm_kinds, only: wp, pi
  implicit none
  private

  integer, parameter, public :: REGIME_STICK = 0     !! both contacts closed, contact 1 sticks
  !> contact 1 slides, T1 = +N1 min(tan(phi_g), tan(alpha)) (Coulomb or side-force limit)
  integer, parameter, public :: REGIME_SLIP_POS = 1
  integer, parameter, public :: REGIME_SLIP_NEG = -1 !! contact 1 slides, T1 = -tan(phi_g) N1
  integer, parameter, public :: REGIME_OPEN = 2      !! no force (mechanism, contact 1 open)

  integer, parameter :: MAXIT = 80                   !! Newton/bisection iterations per solve
  real(wp), parameter :: TOL_ANGLE = 1.0e-14_wp      !! convergence of alpha (rad)
  !> A Newton step this small is in the quadratic regime: the error left after it is about
  !> |f''/2f'| step^2, estimated from the previous step as step^3/prev^2; when that is below
  !> ERR_QUAD the step is taken without one more evaluation of f (the hexagon geometry is still
  !> recomputed exactly at the new angle; only the derivatives are those of the last evaluation).
  real(wp), parameter :: TOL_QUAD = 1.0e-7_wp   !! largest step taken that way (rad)
  real(wp), parameter :: ERR_QUAD = TOL_ANGLE   !! largest estimated error left (rad)
  integer, parameter :: MAXPASS = 4             !! Newton passes of the batch before hex_solve
  !> Largest Eq. 14 residual, relative to the hexagon's largest force, accepted where a
  !> solve ends on a collapsed bracket instead of a Newton step (a jump of f, not a root)
  real(wp), parameter :: EQ14_TOL = 1.0e-6_wp

  !> Contact and geometric constants of a hexagon.
  type, public :: hex_params
    real(wp) :: kn = 0.0_wp   !! normal contact stiffness (force/length)
    real(wp) :: kt = 0.0_wp   !! tangential contact stiffness (force/length)
    real(wp) :: mu = 0.0_wp   !! tan(phi_g)
    real(wp) :: d0 = 0.0_wp   !! free contact length 2 rg (length)
    real(wp) :: h = 0.0_wp    !! out-of-plane thickness (length)
  end type hex_params

  !> Result of one hexagon solve. Sensitivities are with respect to the inputs
  !> z = (l1, l2, alpha_old, T_old) of that solve.
  type, public :: hex_result
    real(wp) :: c, s       !! cos, sin of the new opening angle
    real(wp) :: t          !! new tangential force T1 (force)
    real(wp) :: n1, n2     !! normal forces (force)
    real(wp) :: d1, d2     !! branch lengths (length)
    integer :: regime      !! REGIME_* of the new state
    real(wp) :: da(4)      !! d alpha / d z
    real(wp) :: dt(4)      !! d T1 / d z
    real(wp) :: s1, s2     !! Love moments v s1, v s2 (force*length)
    real(wp) :: v          !! hexagon volume (length^3)
    real(wp) :: ds1(4), ds2(4), dv(4)  !! their d / d z
  end type hex_result

  public :: hex_solve, hex_solve_batch, hex_init, hex_regime, rotate_angle, expm_small, &
            expm_batch, length_factors

contains

  !> exp(x), with a Taylor series for the small arguments of strain sub-increments.
  pure elemental real(wp) function expm_small(x)
    real(wp), intent(in) :: x  !! argument (-)
    if (abs(x) < 1.0e-2_wp) then
      expm_small = exp_series(x)
    else
      expm_small = exp(x)
    end if
  end function expm_small

  !> y = expm_small(x) for n arguments at once, bit for bit: the series for all (a loop that
  !> vectorises), the intrinsic where |x| >= 1e-2 behind one count.
  pure subroutine expm_batch(n, x, y)
    integer, intent(in) :: n        !! arguments
    real(wp), intent(in) :: x(n)    !! arguments (-)
    real(wp), intent(out) :: y(n)   !! exp(x) (-)
    integer :: i, nr
    nr = 0
    do i = 1, n
      y(i) = exp_series(x(i))
      nr = nr + merge(1, 0, abs(x(i)) >= 1.0e-2_wp)
    end do
    if (nr == 0) return
    ! (not vectorised: a vector exp need not round as the scalar one)
!GCC$ novector
    do i = 1, n
      if (abs(x(i)) >= 1.0e-2_wp) y(i) = exp(x(i))
    end do
  end subroutine expm_batch

  !> The Taylor series of expm_small (truncation below 3e-21 for |x| < 1e-2), without the branch.
  !> The length factors exp(-en), exp(-et) of n steps as hex_solve_batch takes them (the
  !> series, or the intrinsic for both where max(|en|, |et|) >= 1e-2), for a caller that
  !> hands them to several batches on the same directions (hex_solve_batch's e1, e2).
  pure subroutine length_factors(n, en, et, e1, e2)
    integer, intent(in) :: n                   !! steps
    real(wp), intent(in) :: en(n), et(n)       !! n.deps.n and t.deps.t (-)
    real(wp), intent(out) :: e1(n), e2(n)      !! exp(-en), exp(-et) (-)
    integer :: i, nr
    nr = 0
    do i = 1, n
      e1(i) = exp_series(-en(i))
      e2(i) = exp_series(-et(i))
      nr = nr + merge(1, 0, max(abs(en(i)), abs(et(i))) >= 1.0e-2_wp)
    end do
    if (nr == 0) return
    do i = 1, n
      if (max(abs(en(i)), abs(et(i))) >= 1.0e-2_wp) then
        e1(i) = exp(-en(i))
        e2(i) = exp(-et(i))
      end if
    end do
  end subroutine length_factors

  pure elemental real(wp) function exp_series(x)
    real(wp), intent(in) :: x  !! argument, |x| < 1e-2 (-)
    exp_series = 1.0_wp + x*(1.0_wp + x*(0.5_wp + x*(1.0_wp/6.0_wp + x*(1.0_wp/24.0_wp &
                 + x*(1.0_wp/120.0_wp + x*(1.0_wp/720.0_wp + x*(1.0_wp/5040.0_wp)))))))
  end function exp_series

  !> cos and sin of (alpha0 + delta) from those of alpha0, without a trigonometric call for
  !> the small delta of an increment (Taylor series, truncation below 1e-20 for |delta| < 0.05).
  pure subroutine rotate_angle(c0, s0, delta, c, s)
    real(wp), intent(in) :: c0, s0   !! cos, sin of the old angle (-)
    real(wp), intent(in) :: delta    !! angle change (rad)
    real(wp), intent(out) :: c, s    !! cos, sin of the new angle (-)
    real(wp) :: cd, sd, d2
    if (abs(delta) < 1.0e-4_wp) then
      ! truncation below delta**6/720 < 2e-27
      d2 = delta*delta
      cd = 1.0_wp - d2*(0.5_wp - d2*(1.0_wp/24.0_wp))
      sd = delta*(1.0_wp - d2*(1.0_wp/6.0_wp - d2*(1.0_wp/120.0_wp)))
    else if (abs(delta) < 5.0e-2_wp) then
      d2 = delta*delta
      cd = 1.0_wp - d2*(0.5_wp - d2*(1.0_wp/24.0_wp - d2*(1.0_wp/720.0_wp &
           - d2*(1.0_wp/40320.0_wp))))
      sd = delta*(1.0_wp - d2*(1.0_wp/6.0_wp - d2*(1.0_wp/120.0_wp - d2*(1.0_wp/5040.0_wp &
           - d2*(1.0_wp/362880.0_wp)))))
    else
      cd = cos(delta)
      sd = sin(delta)
    end if
    c = c0*cd - s0*sd
    s = s0*cd + c0*sd
  end subroutine rotate_angle

  !> Solve one hexagon for prescribed end-of-step lengths l1, l2 from the old state
  !> (cos, sin of alpha_old; T_old). `ok` is false if the root could not be found.
  pure subroutine hex_solve(p, l1, l2, c0, s0, t0, r, ok)
    type(hex_params), intent(in) :: p   !! contact constants
    real(wp), intent(in) :: l1, l2      !! hexagon length and width at the end of step (length)
    real(wp), intent(in) :: c0, s0      !! cos, sin of alpha_old (-)
    real(wp), intent(in) :: t0          !! T1 at the start of the step (force)
    type(hex_result), intent(out) :: r  !! new state, Love moments and sensitivities
    logical, intent(out) :: ok          !! false if no root was found

    real(wp) :: d0, kn, kt, mu, delta, lo, hi, c, s, d1, d2, n1, n2, tt, lim, t, xi
    real(wp) :: dd1, dd2, dn1, dn2, dtx, f, fp, stp, newd, inv2s, inv_s, inv_fp, prev
    real(wp) :: pn1(4), pn2(4), pd2(4), pt(4), fz(4), dn1z(4), dn2z(4), dd2z(4), dtz(4)
    real(wp) :: f2, df2(4), inv_c, tanb
    integer :: it, reg
    logical :: bracketed, side, done

    d0 = p%d0
    kn = p%kn
    kt = p%kt
    mu = p%mu
    ok = .true.

    if (l2*l2 + (l1 - d0)**2 >= 4.0_wp*d0*d0) then
      call open_hexagon(p, l1, l2, c0, s0, r)
      return
    end if
    if (l1 - d0 < mu*l2) then
      ! cot(alpha_b) < tan(phi_g): the root may need contact 2 open (module header; never
      ! with Table 2, whose hexagons take the code below unchanged)
      call hex_solve_open2(p, l1, l2, c0, s0, t0, r, ok, done)
      if (done) return
    end if

    ! Both contacts closed at the root: safeguarded Newton on delta = alpha - alpha_old.
    delta = 0.0_wp
    lo = -huge(1.0_wp)
    hi = huge(1.0_wp)
    bracketed = .false.
    ok = .false.
    reg = REGIME_STICK
    side = .false.
    xi = 0.0_wp
    tanb = 0.0_wp
    inv_s = 1.0_wp
    inv_fp = -1.0_wp
    prev = 0.0_wp
    c = c0; s = s0; d1 = 0.0_wp; d2 = 0.0_wp; n1 = 0.0_wp; n2 = 0.0_wp; t = 0.0_wp
    dd1 = 0.0_wp; dd2 = 0.0_wp; dn1 = 0.0_wp; dn2 = 0.0_wp; dtx = 0.0_wp; fp = -1.0_wp
    do it = 1, MAXIT
      call rotate_angle(c0, s0, delta, c, s)
      if (s > 0.0_wp) then
        inv_s = 1.0_wp/s
        d1 = 0.5_wp*l2*inv_s
        d2 = l1 - 2.0_wp*d1*c
      end if
      if (s <= 0.0_wp .or. d1 >= d0 .or. d2 >= d0) then
        ! Outside the closed region: contact 1 open means alpha < alpha_a (f > 0),
        ! contact 2 open means alpha > alpha_b (f < 0). Bisect inside the exact bracket.
        if (s <= 0.0_wp .or. d1 >= d0) then
          lo = max(lo, delta)
        else
          hi = min(hi, delta)
        end if
        if (.not. bracketed) call closed_bracket(l1, l2, d0, c0, s0, lo, hi)
        bracketed = .true.
        delta = 0.5_wp*(lo + hi)
        cycle
      end if

      n1 = kn*(d0 - d1)
      n2 = kn*(d0 - d2)
      dd1 = -d1*c*inv_s             ! d d1 / d alpha
      dd2 = 2.0_wp*d1*inv_s         ! d d2 / d alpha
      dn1 = -kn*dd1
      dn2 = -kn*dd2
      tt = t0 + kt*d1*delta         ! elastic trial of Eq. 19
      lim = mu*n1                   ! Coulomb limit on the end-of-step normal force
      side = tt*c*inv_s > n1 .and. s < mu*abs(c)
      if (side) then
        ! side-force limit (module header): the trial would pull the side grain outward
        ! (F2 < 0) within the Coulomb cone; contact 1 slides at F2 = 0, T1 = N1 tan(alpha)
        inv_c = 1.0_wp/c
        tanb = s*inv_c
        reg = merge(REGIME_SLIP_POS, REGIME_SLIP_NEG, c > 0.0_wp)
        t = n1*tanb
        dtx = dn1*tanb + n1*inv_c*inv_c
      else if (abs(tt) <= lim) then
        reg = REGIME_STICK
        t = tt
        dtx = kt*(d1 + delta*dd1)
      else
        xi = sign(1.0_wp, tt)
        reg = merge(REGIME_SLIP_POS, REGIME_SLIP_NEG, xi > 0.0_wp)
        t = xi*lim
        dtx = xi*mu*dn1
      end if
      f = n2 - n1*c - t*s                       ! Eq. 14
      fp = dn2 - dn1*c + n1*s - dtx*s - t*c
      if (f > 0.0_wp) then
        lo = max(lo, delta)
      else
        hi = min(hi, delta)
      end if
      if (f == 0.0_wp) then
        inv_fp = 1.0_wp/fp
        ok = .true.
        exit
      end if
      if (fp < 0.0_wp) then
        inv_fp = 1.0_wp/fp
        stp = -f*inv_fp
        ! without a previous step to estimate the curvature, assume |f''/2f'| <= 10 /rad
        if (abs(stp) <= TOL_QUAD .and. (abs(stp)**3 <= ERR_QUAD*prev**2 .or. &
            abs(stp) <= sqrt(0.1_wp*ERR_QUAD)) .and. delta + stp > lo .and. delta + stp < hi) then
          ! last step, taken without a new evaluation of f (see TOL_QUAD)
          delta = delta + stp
          call rotate_angle(c0, s0, delta, c, s)
          inv_s = 1.0_wp/s
          d1 = 0.5_wp*l2*inv_s
          d2 = l1 - 2.0_wp*d1*c
          n1 = kn*(d0 - d1)
          n2 = kn*(d0 - d2)
          tt = t0 + kt*d1*delta
          if (side) then
            tanb = s/c
            t = n1*tanb
          else if (reg == REGIME_STICK) then
            t = tt
          else
            t = xi*mu*n1
          end if
          ! the step must not have crossed a kink (stick/slip, side limit); else evaluate there
          ok = (side .eqv. (tt*c*inv_s > n1 .and. s < mu*abs(c))) .and. (side .or. &
               (reg == REGIME_STICK .and. abs(tt) <= mu*n1) .or. &
               (reg /= REGIME_STICK .and. abs(tt) > mu*n1))
          if (ok) exit
          cycle
        end if
        newd = delta + stp
        prev = stp
      else
        newd = lo - 1.0_wp   ! force a bisection
      end if
      if (.not. (newd > lo .and. newd < hi)) then
        if (.not. bracketed) call closed_bracket(l1, l2, d0, c0, s0, lo, hi)
        bracketed = .true.
        newd = 0.5_wp*(lo + hi)
      end if
      if (bracketed .and. hi - lo <= TOL_ANGLE) then
        inv_fp = 1.0_wp/fp
        ! a collapsed bracket is a root only where Eq. 14 holds there: across a jump of f
        ! (degenerate geometry, alpha near 0 or pi) there is no equilibrium, and the solve
        ! fails (a cutback) rather than return a hexagon out of balance
        ok = abs(f) <= EQ14_TOL*max(n1, n2, abs(t))
        exit
      end if
      delta = newd
    end do
    if (.not. ok) return

    ! Converged at delta (all quantities above are evaluated there).
    r%c = c
    r%s = s
    r%t = t
    r%n1 = n1
    r%n2 = n2
    r%d1 = d1
    r%d2 = d2
    r%regime = reg

    ! Partial derivatives at fixed alpha with respect to z = (l1, l2, alpha_old, T_old),
    ! with 1/sin and 1/f' of the last evaluation (a first-order update away at most, see
    ! TOL_QUAD: a relative error below 1e-8 in the tangent).
    inv2s = 0.5_wp*inv_s
    pd2 = [1.0_wp, -c*inv_s, 0.0_wp, 0.0_wp]
    pn1 = [0.0_wp, -kn*inv2s, 0.0_wp, 0.0_wp]
    pn2 = -kn*pd2
    if (side) then
      pt = tanb*pn1
    else if (reg == REGIME_STICK) then
      pt = [0.0_wp, kt*delta*inv2s, -kt*d1, 1.0_wp]
    else
      pt = xi*mu*pn1
    end if
    fz = pn2 - c*pn1 - s*pt
    ! Implicit function theorem on f(alpha; z) = 0.
    r%da = -fz*inv_fp
    dtz = pt + dtx*r%da
    dn1z = pn1 + dn1*r%da
    dn2z = pn2 + dn2*r%da
    dd2z = pd2 + dd2*r%da
    r%dt = dtz

    ! Love moments (Eqs 22-23) and volume, with their sensitivities.
    f2 = n1*s - t*c
    r%s1 = 2.0_wp*n2*l1
    r%s2 = 2.0_wp*f2*l2
    r%v = 0.5_wp*p%h*l2*(l1 + d2)
    r%ds1 = 2.0_wp*l1*dn2z
    r%ds1(1) = r%ds1(1) + 2.0_wp*n2
    df2 = dn1z*s - dtz*c + (n1*c + t*s)*r%da
    r%ds2 = 2.0_wp*l2*df2
    r%ds2(2) = r%ds2(2) + 2.0_wp*f2
    r%dv = 0.5_wp*p%h*l2*dd2z
    r%dv(1) = r%dv(1) + 0.5_wp*p%h*l2
    r%dv(2) = r%dv(2) + 0.5_wp*p%h*(l1 + d2)
  end subroutine hex_solve


  !> hex_solve for a batch of hexagons, with sensitivities with respect to (l1, l2) only
  !> (what one sub-increment needs). Written as branch-free passes that the compiler
  !> vectorises, on the runs of consecutive hexagons of one kind (the closed hexagons and the
  !> mechanisms of a loading each fill a few arcs of directions), in place: no packing.
  !> On a run of hexagons with both contacts closed, batch_first evaluates Eq. 14 at alpha_old
  !> and takes a Newton step, then batch_newton evaluates again and takes the last step
  !> (TOL_QUAD); the few whose step is still too large are packed and go round again. On a
  !> run of mechanisms, batch_open gives the closed form of open_hexagon. Hexagons that leave
  !> this fast path (an open contact met on the way, a stick/slip kink crossed, a large step,
  !> an opening angle where the side-force limit may bind) are solved by hex_solve. The
  !> results are those of hex_solve to its convergence tolerance.
  !> With open1 (the renewal update, hmod_physics): a closed hexagon whose contact 1 is open at
  !> alpha_old (d1 >= 2 rg there: the root lies above alpha_a, where contact 1 just touches; the
  !> hexagons born at the previous increment, both contacts just touching, are such) starts its
  !> Newton passes from alpha_a (batch_open1) instead of going to hex_solve. [choice: opt-in,
  !> so that the paper model's hexagons keep hex_solve's iterates and its results bit for bit]
  pure subroutine hex_solve_batch(p, nk, en, et, l1o, l2o, c0, s0, t0, l1, l2, c, s, t, reg, &
                                  s1, s2, v, ds1, ds2, dv, ok, open1, e1, e2)
    type(hex_params), intent(in) :: p     !! contact constants
    integer, intent(in) :: nk             !! hexagons in the batch
    real(wp), intent(in) :: en(nk), et(nk)   !! n.deps.n and t.deps.t of the step (-)
    real(wp), intent(in) :: l1o(nk), l2o(nk) !! lengths at the start of the step (length)
    real(wp), intent(out) :: l1(nk), l2(nk)  !! lengths at the end of the step (Eqs 9-10)
    real(wp), intent(in) :: c0(nk), s0(nk)   !! cos, sin of alpha_old (-)
    real(wp), intent(in) :: t0(nk)           !! T1 at the start of the step (force)
    real(wp), intent(out) :: c(nk), s(nk), t(nk)  !! new cos, sin, T1
    integer, intent(out) :: reg(nk)          !! REGIME_* codes
    real(wp), intent(out) :: s1(nk), s2(nk), v(nk)   !! Love moments and volume
    real(wp), intent(out) :: ds1(2, nk), ds2(2, nk), dv(2, nk)  !! their d / d(l1, l2)
    logical, intent(out) :: ok            !! false if some hexagon could not be solved
    logical, intent(in), optional :: open1   !! start from alpha_a where contact 1 is open
    ! the length factors exp(-en), exp(-et), from length_factors (a caller that solves several
    ! cohorts on the same directions computes them once)
    real(wp), intent(in), optional :: e1(nk), e2(nk)  !! exp(-en), exp(-et) (-)
    real(wp) :: sidem
    real(wp) :: bad(nk), mech(nk), dl(nk), prev(nk), retry(nk)
    ! packed hexagons that take another Newton iteration
    real(wp) :: pl1(nk), pl2(nk), pc0(nk), ps0(nk), pt0(nk), pdl(nk), pprev(nk), pretry(nk)
    real(wp) :: pc(nk), ps(nk), pt(nk), ps1(nk), ps2(nk), pv(nk), pbad(nk)
    real(wp) :: pds1(2, nk), pds2(2, nk), pdv(2, nk)
    integer :: preg(nk), idx(nk), i, j, np, nr, pass, a, b, ngood
    type(hex_result) :: r
    logical :: lok

    ok = .true.
    ! The side-force limit (module header) needs sin(alpha) < tan(phi_g) |cos(alpha)|. The fast
    ! path moves alpha by less than 0.05 rad + TOL_QUAD, over which sin - mu |cos| changes by
    ! at most sqrt(1 + mu^2) per radian: where it exceeds sidem at alpha_old the limit cannot
    ! bind, elsewhere (alpha near or below phi_g) hex_solve takes the hexagon. [choice: one
    ! compare per hexagon here; vectorising the limit cost 8 % on every hexagon]
    sidem = 6.0e-2_wp*sqrt(1.0_wp + p%mu*p%mu)

    ! Kinematic localisation (Eqs 9-10), integrated exactly over the step
    nr = 0
    if (present(e1) .and. present(e2)) then
      do i = 1, nk
        l1(i) = l1o(i)*e1(i)
        l2(i) = l2o(i)*e2(i)
      end do
    else
      do i = 1, nk
        l1(i) = l1o(i)*exp_series(-en(i))
        l2(i) = l2o(i)*exp_series(-et(i))
      end do
      ! beyond the series' range (sub-increments above 1e-2): the intrinsic, behind one
      ! batch-wide check (a vectorised count)
      do i = 1, nk
        nr = nr + merge(1, 0, max(abs(en(i)), abs(et(i))) >= 1.0e-2_wp)
      end do
    end if
    if (nr > 0) then
      do i = 1, nk
        if (max(abs(en(i)), abs(et(i))) >= 1.0e-2_wp) then
          l1(i) = l1o(i)*exp(-en(i))
          l2(i) = l2o(i)*exp(-et(i))
        end if
      end do
    end if
    do i = 1, nk
      mech(i) = l2(i)**2 + (l1(i) - p%d0)**2 - 4.0_wp*p%d0*p%d0     ! >= 0: a mechanism
    end do

    ! The runs of closed hexagons (mech < 0) and of mechanisms, each solved in place.
    a = 1
    do while (a <= nk)
      b = a
      if (mech(a) < 0.0_wp) then
        do while (b < nk)
          if (.not. mech(b + 1) < 0.0_wp) exit
          b = b + 1
        end do
        call batch_first(p, sidem, b - a + 1, l1(a:b), l2(a:b), c0(a:b), s0(a:b), t0(a:b), &
                         dl(a:b), bad(a:b), ngood)
        prev(a:b) = dl(a:b)
        if (present(open1)) then
          if (open1 .and. ngood < b - a + 1) then
            call batch_open1(p, sidem, b - a + 1, l1(a:b), l2(a:b), c0(a:b), s0(a:b), t0(a:b), &
                             dl(a:b), prev(a:b), bad(a:b), ngood)
          end if
        end if
        if (ngood > 0) then
          call batch_newton(p, b - a + 1, l1(a:b), l2(a:b), c0(a:b), s0(a:b), t0(a:b), &
                            dl(a:b), prev(a:b), c(a:b), s(a:b), t(a:b), reg(a:b), s1(a:b), &
                            s2(a:b), v(a:b), ds1(:, a:b), ds2(:, a:b), dv(:, a:b), bad(a:b), &
                            retry(a:b))
        else
          ! (large increments) every hexagon of the run goes to hex_solve
          retry(a:b) = 1.0_wp
        end if
      else
        do while (b < nk)
          if (mech(b + 1) < 0.0_wp) exit
          b = b + 1
        end do
        call batch_open(p, b - a + 1, l1(a:b), l2(a:b), c0(a:b), s0(a:b), c(a:b), s(a:b), &
                        t(a:b), reg(a:b), s1(a:b), s2(a:b), v(a:b), ds1(:, a:b), ds2(:, a:b), &
                        dv(:, a:b), bad(a:b), retry(a:b))
      end if
      a = b + 1
    end do

    ! Another Newton iteration for the hexagons whose step was still too large (packed), up to
    ! MAXPASS passes in all (the loops over the batch only where there is one: counts first,
    ! vectorised).
    nr = 0
    do i = 1, nk
      nr = nr + merge(1, 0, retry(i) < 0.0_wp)
    end do
    np = 0
    if (nr > 0) then
    do i = 1, nk
      if (retry(i) < 0.0_wp) then
        np = np + 1
        idx(np) = i
        pl1(np) = l1(i)
        pl2(np) = l2(i)
        pc0(np) = c0(i)
        ps0(np) = s0(i)
        pt0(np) = t0(i)
        pdl(np) = dl(i)
        pprev(np) = prev(i)
        pbad(np) = -1.0_wp
      end if
    end do
    end if
    do pass = 2, MAXPASS
      if (np == 0) exit
      call batch_newton(p, np, pl1, pl2, pc0, ps0, pt0, pdl, pprev, pc, ps, pt, preg, ps1, ps2, &
                        pv, pds1, pds2, pdv, pbad, pretry)
      ! unpack the finished ones, pack those that go round again
      nr = 0
      do j = 1, np
        if (pretry(j) < 0.0_wp .and. pass < MAXPASS) then
          nr = nr + 1
          idx(nr) = idx(j)
          pl1(nr) = pl1(j)
          pl2(nr) = pl2(j)
          pc0(nr) = pc0(j)
          ps0(nr) = ps0(j)
          pt0(nr) = pt0(j)
          pdl(nr) = pdl(j)
          pprev(nr) = pprev(j)
          pbad(nr) = -1.0_wp
          cycle
        end if
        i = idx(j)
        bad(i) = pbad(j)
        c(i) = pc(j)
        s(i) = ps(j)
        t(i) = pt(j)
        reg(i) = preg(j)
        s1(i) = ps1(j)
        s2(i) = ps2(j)
        v(i) = pv(j)
        ds1(:, i) = pds1(:, j)
        ds2(:, i) = pds2(:, j)
        dv(:, i) = pdv(:, j)
      end do
      np = nr
    end do

    ! Hexagons off the fast path: the robust scalar solve.
    nr = 0
    do i = 1, nk
      nr = nr + merge(0, 1, bad(i) < 0.0_wp)
    end do
    if (nr == 0) return
    do i = 1, nk
      if (bad(i) < 0.0_wp) cycle
      call hex_solve(p, l1(i), l2(i), c0(i), s0(i), t0(i), r, lok)
      if (.not. lok) then
        ok = .false.
        reg(i) = -99
        cycle
      end if
      c(i) = r%c
      s(i) = r%s
      t(i) = r%t
      reg(i) = r%regime
      s1(i) = r%s1
      s2(i) = r%s2
      v(i) = r%v
      ds1(:, i) = r%ds1(1:2)
      ds2(:, i) = r%ds2(1:2)
      dv(:, i) = r%dv(1:2)
    end do
  end subroutine hex_solve_batch

  !> First pass of hex_solve_batch on n closed hexagons (branch-free): Eq. 14 at alpha_old
  !> (delta = 0, no rotation needed) and one Newton step dl. Conditions are kept as numbers:
  !> bad >= 0 where that evaluation is not usable (then dl = 0, and hex_solve takes the hexagon).
  pure subroutine batch_first(p, sidem, n, l1, l2, c0, s0, t0, dl, bad, ngood)
    type(hex_params), intent(in) :: p     !! contact constants
    real(wp), intent(in) :: sidem         !! margin of the side-force limit (hex_solve_batch)
    integer, intent(in) :: n              !! hexagons
    real(wp), intent(in) :: l1(n), l2(n)  !! lengths at the end of the step (length)
    real(wp), intent(in) :: c0(n), s0(n)  !! cos, sin of alpha_old (-)
    real(wp), intent(in) :: t0(n)         !! T1 at the start of the step (force)
    real(wp), intent(out) :: dl(n)        !! Newton step (rad)
    real(wp), intent(out) :: bad(n)       !! >= 0: not on the fast path
    integer, intent(out) :: ngood         !! hexagons still on the fast path
    real(wp) :: d0, kn, kt, mu, inv_s, d1, d2, n1, n2, dd1, dd2, dn1, dn2, lim, m, xi, tt, dtx
    real(wp) :: f, fp, stp, q
    integer :: j
    ngood = 0
    d0 = p%d0
    kn = p%kn
    kt = p%kt
    mu = p%mu
    do j = 1, n
      inv_s = 1.0_wp/s0(j)
      d1 = 0.5_wp*l2(j)*inv_s
      d2 = l1(j) - 2.0_wp*d1*c0(j)
      n1 = kn*(d0 - d1)
      n2 = kn*(d0 - d2)
      dd1 = -d1*c0(j)*inv_s
      dd2 = 2.0_wp*d1*inv_s
      dn1 = -kn*dd1
      dn2 = -kn*dd2
      lim = mu*n1
      m = 0.5_wp + sign(0.5_wp, lim - abs(t0(j)))     ! 1 if the contact sticks, else 0
      xi = sign(1.0_wp, t0(j))
      tt = m*t0(j) + (1.0_wp - m)*xi*lim
      dtx = m*kt*d1 + (1.0_wp - m)*xi*mu*dn1
      f = n2 - n1*c0(j) - tt*s0(j)
      fp = dn2 - dn1*c0(j) + n1*s0(j) - dtx*s0(j) - tt*c0(j)
      stp = -f/fp
      ! a hexagon whose side-force limit could bind on the fast path goes to hex_solve (see
      ! sidem); the passes here know only the Coulomb limit
      q = max(d1 - d0, d2 - d0, fp, abs(stp) - 5.0e-2_wp, sidem - (s0(j) - mu*abs(c0(j))))
      bad(j) = merge(-1.0_wp, 1.0_wp, q < 0.0_wp)
      dl(j) = merge(stp, 0.0_wp, q < 0.0_wp)
      ngood = ngood + merge(1, 0, q < 0.0_wp)
    end do
  end subroutine batch_first

  !> The closed hexagons of a run that batch_first left off the fast path because contact 1
  !> is open at alpha_old (d1 >= 2 rg, alpha_old < alpha_a < 90 deg): Eq. 14 at alpha_a
  !> (sin = l2/(2 rg): N1 = 0, so contact 1 slides, T1 = 0, f = N2 > 0) and one Newton step
  !> with the derivative of the sliding side, dl = alpha_a - alpha_old + step; batch_newton
  !> goes on from there (f decreases strictly over the closed interval, so its root is hex_solve's).
  !> Only where alpha_a - alpha_old is below 0.05 rad (the range of batch_newton's rotation),
  !> the step leaves alpha_a upwards and the side-force margin holds at alpha_old (as in
  !> batch_first); the others keep bad >= 0 (hex_solve). ngood counts the hexagons on the path.
  pure subroutine batch_open1(p, sidem, n, l1, l2, c0, s0, t0, dl, prev, bad, ngood)
    type(hex_params), intent(in) :: p     !! contact constants
    real(wp), intent(in) :: sidem         !! margin of the side-force limit (hex_solve_batch)
    integer, intent(in) :: n              !! hexagons
    real(wp), intent(in) :: l1(n), l2(n)  !! lengths at the end of the step (length)
    real(wp), intent(in) :: c0(n), s0(n)  !! cos, sin of alpha_old (-)
    real(wp), intent(in) :: t0(n)         !! T1 at the start of the step (force)
    real(wp), intent(inout) :: dl(n)      !! Newton iterate (rad)
    real(wp), intent(inout) :: prev(n)    !! the last Newton step (rad)
    real(wp), intent(inout) :: bad(n)     !! >= 0: not on the fast path
    integer, intent(inout) :: ngood       !! hexagons on the fast path
    real(wp) :: d0, kn, kt, mu, sa, ca, sd, cd, x, x2, da, d2, n2, dd1, dd2, dn1, dn2, xi, fp, stp
    integer :: j
    d0 = p%d0
    kn = p%kn
    kt = p%kt
    mu = p%mu
    do j = 1, n
      if (bad(j) < 0.0_wp) cycle
      if (.not. (c0(j) > 0.0_wp .and. s0(j) > 0.0_wp .and. 0.5_wp*l2(j) >= d0*s0(j))) cycle
      if (.not. sidem - (s0(j) - mu*abs(c0(j))) < 0.0_wp) cycle
      ! alpha_a (below 90 deg: sa < 1 for a closed hexagon, l2 < 2 d0) and alpha_a - alpha_old
      sa = 0.5_wp*l2(j)/d0
      if (.not. sa < 1.0_wp) cycle
      ca = sqrt(1.0_wp - sa*sa)
      sd = sa*c0(j) - ca*s0(j)
      cd = ca*c0(j) + sa*s0(j)
      if (.not. (cd > 0.0_wp .and. sd >= 0.0_wp .and. sd < 5.0e-2_wp*cd)) cycle
      ! atan(sd/cd), series (|x| < 0.05: truncation below 1e-22)
      x = sd/cd
      x2 = x*x
      da = x*(1.0_wp - x2*(1.0_wp/3.0_wp - x2*(1.0_wp/5.0_wp - x2*(1.0_wp/7.0_wp &
           - x2*(1.0_wp/9.0_wp - x2*(1.0_wp/11.0_wp - x2*(1.0_wp/13.0_wp)))))))
      ! Eq. 14 at alpha_a: d1 = d0, N1 = 0, T1 = 0 (sliding, the limit is 0)
      d2 = l1(j) - 2.0_wp*d0*ca
      n2 = kn*(d0 - d2)
      dd1 = -d0*ca/sa
      dd2 = 2.0_wp*d0/sa
      dn1 = -kn*dd1
      dn2 = -kn*dd2
      xi = sign(1.0_wp, t0(j) + kt*d0*da)
      fp = dn2 - dn1*ca - xi*mu*dn1*sa
      if (.not. (n2 > 0.0_wp .and. fp < 0.0_wp)) cycle
      stp = -n2/fp
      if (.not. da + stp < 5.0e-2_wp) cycle
      dl(j) = da + stp
      prev(j) = stp
      bad(j) = -1.0_wp
      ngood = ngood + 1
    end do
  end subroutine batch_open1

  !> One Newton pass of hex_solve_batch on n closed hexagons (branch-free): evaluate at
  !> delta = dl, take the last step without a new evaluation (TOL_QUAD, exact geometry at the
  !> new angle), sensitivities to (l1, l2). On return retry < 0 where the evaluation was valid
  !> but the step too large for that: dl, prev are then the next iterate and this step (another
  !> pass); bad >= 0 where the hexagon leaves the fast path. bad is read too: a hexagon that
  !> comes in with bad >= 0 keeps it and is not retried.
  pure subroutine batch_newton(p, n, l1, l2, c0, s0, t0, dl, prev, c, s, t, reg, s1, s2, v, &
                               ds1, ds2, dv, bad, retry)
    type(hex_params), intent(in) :: p     !! contact constants
    integer, intent(in) :: n              !! hexagons
    real(wp), intent(in) :: l1(n), l2(n)  !! lengths at the end of the step (length)
    real(wp), intent(in) :: c0(n), s0(n)  !! cos, sin of alpha_old (-)
    real(wp), intent(in) :: t0(n)         !! T1 at the start of the step (force)
    real(wp), intent(inout) :: dl(n)      !! angle change evaluated; on return the next (rad)
    real(wp), intent(inout) :: prev(n)    !! the previous Newton step; on return this one (rad)
    real(wp), intent(out) :: c(n), s(n), t(n)  !! new cos, sin, T1
    integer, intent(out) :: reg(n)        !! REGIME_* codes
    real(wp), intent(out) :: s1(n), s2(n), v(n)   !! Love moments and volume
    real(wp), intent(out) :: ds1(2, n), ds2(2, n), dv(2, n)  !! their d / d(l1, l2)
    real(wp), intent(inout) :: bad(n)     !! >= 0: not on the fast path
    real(wp), intent(out) :: retry(n)     !! < 0: another pass
    real(wp) :: d0, kn, kt, mu, hh
    real(wp) :: inv_s, d1, d2, n1, n2, dd1, dd2, dn1, dn2, tt, lim, xi, dtx, f, fp, inv_fp
    real(wp) :: delta, stp, cc, ss, inv2s, pd2b, pn1b, pn2b, ptb, fzb, daa, dab
    real(wp) :: f2, q, e2, rr, rr2, m, sr, bin
    integer :: j
    d0 = p%d0
    kn = p%kn
    kt = p%kt
    mu = p%mu
    hh = 0.5_wp*p%h
    do j = 1, n
      bin = bad(j)
      delta = dl(j)
      ! cos, sin of alpha_old + delta, series valid for |delta| < 5e-2 (error < 1e-20)
      e2 = delta*delta
      q = 1.0_wp - e2*(0.5_wp - e2*(1.0_wp/24.0_wp - e2*(1.0_wp/720.0_wp - e2*(1.0_wp/40320.0_wp))))
      sr = delta*(1.0_wp - e2*(1.0_wp/6.0_wp - e2*(1.0_wp/120.0_wp - e2*(1.0_wp/5040.0_wp &
           - e2*(1.0_wp/362880.0_wp)))))
      cc = c0(j)*q - s0(j)*sr
      ss = s0(j)*q + c0(j)*sr
      inv_s = 1.0_wp/ss
      d1 = 0.5_wp*l2(j)*inv_s
      d2 = l1(j) - 2.0_wp*d1*cc
      n1 = kn*(d0 - d1)
      n2 = kn*(d0 - d2)
      dd1 = -d1*cc*inv_s
      dd2 = 2.0_wp*d1*inv_s
      dn1 = -kn*dd1
      dn2 = -kn*dd2
      tt = t0(j) + kt*d1*delta
      lim = mu*n1
      m = 0.5_wp + sign(0.5_wp, lim - abs(tt))
      xi = sign(1.0_wp, tt)
      q = m*tt + (1.0_wp - m)*xi*lim
      dtx = m*kt*(d1 + delta*dd1) + (1.0_wp - m)*xi*mu*dn1
      f = n2 - n1*cc - q*ss
      fp = dn2 - dn1*cc + n1*ss - dtx*ss - q*cc
      inv_fp = 1.0_wp/fp
      stp = -f*inv_fp
      rr2 = max(d1 - d0, d2 - d0, fp)              ! < 0: a valid evaluation
      e2 = max(rr2, abs(stp) - TOL_QUAD, abs(stp)**3 - ERR_QUAD*prev(j)**2)
      ! another Newton iteration if the evaluation was valid but the step too large
      retry(j) = max(rr2, -e2, abs(delta + stp) - 5.0e-2_wp, bin)
      prev(j) = stp
      ! last step: exact geometry at alpha_old + delta + stp (rotation to second order)
      delta = delta + stp
      dl(j) = delta
      q = 0.5_wp*stp*stp
      rr = cc
      cc = cc - ss*stp - rr*q
      ss = ss + rr*stp - ss*q
      inv_s = 1.0_wp/ss
      d1 = 0.5_wp*l2(j)*inv_s
      d2 = l1(j) - 2.0_wp*d1*cc
      n1 = kn*(d0 - d1)
      n2 = kn*(d0 - d2)
      tt = t0(j) + kt*d1*delta
      lim = mu*n1
      q = m*tt + (1.0_wp - m)*xi*lim
      ! the regime must be the same on both sides of the last step
      bad(j) = max(e2, d1 - d0, d2 - d0, (2.0_wp*m - 1.0_wp)*(abs(tt) - lim), bin)
      c(j) = cc
      s(j) = ss
      t(j) = q
      reg(j) = int((1.0_wp - m)*xi)
      inv2s = 0.5_wp*inv_s
      pd2b = -cc*inv_s
      pn1b = -kn*inv2s
      pn2b = -kn*pd2b
      ptb = m*kt*delta*inv2s + (1.0_wp - m)*xi*mu*pn1b
      fzb = pn2b - cc*pn1b - ss*ptb
      daa = kn*inv_fp                 ! -(d f / d l1)/f', d f / d l1 = d N2 / d l1 = -kn
      dab = -fzb*inv_fp
      f2 = n1*ss - q*cc
      s1(j) = 2.0_wp*n2*l1(j)
      s2(j) = 2.0_wp*f2*l2(j)
      v(j) = hh*l2(j)*(l1(j) + d2)
      ds1(1, j) = 2.0_wp*l1(j)*(-kn + dn2*daa) + 2.0_wp*n2
      ds1(2, j) = 2.0_wp*l1(j)*(pn2b + dn2*dab)
      ds2(1, j) = 2.0_wp*l2(j)*(dn1*daa*ss - dtx*daa*cc + (n1*cc + q*ss)*daa)
      ds2(2, j) = 2.0_wp*l2(j)*((pn1b + dn1*dab)*ss - (ptb + dtx*dab)*cc &
                  + (n1*cc + q*ss)*dab) + 2.0_wp*f2
      dv(1, j) = hh*l2(j)*(2.0_wp + dd2*daa)
      dv(2, j) = hh*l2(j)*(pd2b + dd2*dab) + hh*(l1(j) + d2)
    end do
  end subroutine batch_newton

  !> The mechanisms of hex_solve_batch (open_hexagon in closed form, branch-free): alpha_old
  !> inside [alpha_b, alpha_a] keeps its angle, above alpha_a it moves to alpha_a; no force.
  !> Those below alpha_b (they move to alpha_b) are done after. bad >= 0 where
  !> alpha_a is not defined (hex_solve takes the hexagon); retry = 1 (no Newton pass).
  pure subroutine batch_open(p, n, l1, l2, c0, s0, c, s, t, reg, s1, s2, v, ds1, ds2, dv, bad, &
                             retry)
    type(hex_params), intent(in) :: p     !! contact constants
    integer, intent(in) :: n              !! hexagons
    real(wp), intent(in) :: l1(n), l2(n)  !! lengths at the end of the step (length)
    real(wp), intent(in) :: c0(n), s0(n)  !! cos, sin of alpha_old (-)
    real(wp), intent(out) :: c(n), s(n), t(n)  !! new cos, sin, T1
    integer, intent(out) :: reg(n)        !! REGIME_OPEN
    real(wp), intent(out) :: s1(n), s2(n), v(n)   !! Love moments (zero) and volume
    real(wp), intent(out) :: ds1(2, n), ds2(2, n), dv(2, n)  !! their d / d(l1, l2)
    real(wp), intent(out) :: bad(n)       !! >= 0: not on the fast path
    real(wp), intent(out) :: retry(n)     !! 1: no Newton pass
    real(wp) :: d0, hh, inv_s, d1, d2, rr, rr2, cc, ss, daa, dab, dd2, ssa, cca, daba, bada, ma
    real(wp) :: below(n), h0, cm, rsc, mb
    integer :: j, nbel
    logical :: at_a
    d0 = p%d0
    h0 = 0.5_wp/d0
    hh = 0.5_wp*p%h
    nbel = 0
    do j = 1, n
      inv_s = 1.0_wp/s0(j)
      d1 = 0.5_wp*l2(j)*inv_s
      d2 = l1(j) - 2.0_wp*d1*c0(j)
      below(j) = merge(1.0_wp, -1.0_wp, d2 < d0)
      nbel = nbel + merge(1, 0, d2 < d0)
      ! above alpha_a (contact 1 would overlap): to alpha_a, where it just touches
      at_a = d1 < d0
      ssa = l2(j)*h0
      cca = sqrt(max(0.0_wp, 1.0_wp - ssa*ssa))
      ! (where alpha_a is defined, ssa < 1 and cca >= 1.49e-8: the bound 1e-8 changes nothing
      ! there and keeps daba finite elsewhere, where it is multiplied by 0 below)
      cm = max(cca, 1.0e-8_wp)
      ! 1/ssa and 1/cm from one division (ssa = l2/(2 d0) > 0, 1e-8 <= cm <= 1)
      rsc = 1.0_wp/(ssa*cm)
      daba = h0*(rsc*ssa)
      ! (alpha_a undefined: hex_solve; the hexagons below alpha_b are set again below)
      bada = merge(-1.0_wp, 1.0_wp, ssa < 1.0_wp)
      bada = merge(bada, 1.0_wp, cca > 0.0_wp)
      bad(j) = merge(bada, -1.0_wp, at_a)
      ! chosen by a factor 1 or 0, exactly (a merge, or a factor from one, lets the compiler
      ! move the divisions under a condition, and then the loop is not vectorised); ma = 1
      ! where d1 < d0 (d0 - d1, if positive, is a multiple of the spacing of doubles near d0,
      ! far above tiny)
      ma = 0.5_wp + sign(0.5_wp, (d0 - d1) - tiny(1.0_wp))
      cc = ma*cca + (1.0_wp - ma)*c0(j)
      ss = ma*ssa + (1.0_wp - ma)*s0(j)
      dab = ma*daba
      inv_s = ma*(rsc*cm) + (1.0_wp - ma)*inv_s
      d1 = 0.5_wp*l2(j)*inv_s
      d2 = l1(j) - 2.0_wp*d1*cc
      dd2 = 2.0_wp*d1*inv_s
      c(j) = cc
      s(j) = ss
      t(j) = 0.0_wp
      reg(j) = REGIME_OPEN
      s1(j) = 0.0_wp
      s2(j) = 0.0_wp
      ds1(1, j) = 0.0_wp
      ds1(2, j) = 0.0_wp
      ds2(1, j) = 0.0_wp
      ds2(2, j) = 0.0_wp
      retry(j) = 1.0_wp
      v(j) = hh*l2(j)*(l1(j) + d2)
      ! (daa = 0: hh l2 (1 + dd2 daa) = hh l2)
      dv(1, j) = hh*l2(j) + hh*l2(j)
      dv(2, j) = hh*l2(j)*(-cc*inv_s + dd2*dab) + hh*(l1(j) + d2)
    end do
    ! below alpha_b (contact 2 would overlap): to alpha_b, where it just touches. Where most of
    ! the run is below alpha_b, every hexagon is computed in one pass that vectorises, and the
    ! result chosen by a factor 1 or 0, exactly (1 x + 0 y = x: both forms are finite), else
    ! the few one by one [choice: the mechanisms of the renewed cohorts mostly lie at alpha_b,
    ! about 100 a call at 10 % axial strain at NDIR 90, and one by one their square roots and
    ! five divisions were the largest cost of the batch; the paper model's runs have few, and
    ! the pass over all of them would cost it 2-3 %. The same operations per hexagon either
    ! way: the results do not depend on the choice]
    if (nbel == 0) return
    if (2*nbel >= n) then
      do j = 1, n
        mb = 0.5_wp + 0.5_wp*below(j)
        rr2 = l2(j)**2 + (l1(j) - d0)**2
        rr = sqrt(rr2)
        cc = (l1(j) - d0)/rr
        ss = l2(j)/rr
        daa = -l2(j)/rr2
        dab = (l1(j) - d0)/rr2
        inv_s = 1.0_wp/ss
        d1 = 0.5_wp*l2(j)*inv_s
        d2 = l1(j) - 2.0_wp*d1*cc
        dd2 = 2.0_wp*d1*inv_s
        bad(j) = mb*(-1.0_wp) + (1.0_wp - mb)*bad(j)
        c(j) = mb*cc + (1.0_wp - mb)*c(j)
        s(j) = mb*ss + (1.0_wp - mb)*s(j)
        v(j) = mb*(hh*l2(j)*(l1(j) + d2)) + (1.0_wp - mb)*v(j)
        dv(1, j) = mb*(hh*l2(j)*(1.0_wp + dd2*daa) + hh*l2(j)) + (1.0_wp - mb)*dv(1, j)
        dv(2, j) = mb*(hh*l2(j)*(-cc*inv_s + dd2*dab) + hh*(l1(j) + d2)) &
                   + (1.0_wp - mb)*dv(2, j)
      end do
      return
    end if
    do j = 1, n
      if (below(j) < 0.0_wp) cycle
      rr2 = l2(j)**2 + (l1(j) - d0)**2
      rr = sqrt(rr2)
      cc = (l1(j) - d0)/rr
      ss = l2(j)/rr
      daa = -l2(j)/rr2
      dab = (l1(j) - d0)/rr2
      bad(j) = -1.0_wp
      inv_s = 1.0_wp/ss
      d1 = 0.5_wp*l2(j)*inv_s
      d2 = l1(j) - 2.0_wp*d1*cc
      dd2 = 2.0_wp*d1*inv_s
      c(j) = cc
      s(j) = ss
      v(j) = hh*l2(j)*(l1(j) + d2)
      dv(1, j) = hh*l2(j)*(1.0_wp + dd2*daa) + hh*l2(j)
      dv(2, j) = hh*l2(j)*(-cc*inv_s + dd2*dab) + hh*(l1(j) + d2)
    end do
  end subroutine batch_open

  !> hex_solve where contact 2 opens (module header). f(alpha_b) > 0 at the angle alpha_b where
  !> contact 2 just touches (N2 = 0) means that the tangential force of contact 1 there is below
  !> -N1 cot(alpha_b): Eq. 14 then has its root beyond alpha_b, with contact 2 open, where it
  !> reads N1 cos(alpha) + T1 sin(alpha) = 0. That root is found by safeguarded Newton
  !> iterations in (alpha_b, alpha_c), alpha_c = 180 deg - alpha_a being the angle beyond 90 deg
  !> where contact 1 opens again; there f = -N1 cos - T1 sin is continuous, positive at alpha_b
  !> and zero or negative at alpha_c. `done` is false (and nothing else is set) when
  !> f(alpha_b) <= 0: the root has both contacts closed, hex_solve goes on.
  pure subroutine hex_solve_open2(p, l1, l2, c0, s0, t0, r, ok, done)
    type(hex_params), intent(in) :: p   !! contact constants
    real(wp), intent(in) :: l1, l2      !! hexagon length and width at the end of step (length)
    real(wp), intent(in) :: c0, s0      !! cos, sin of alpha_old (-)
    real(wp), intent(in) :: t0          !! T1 at the start of the step (force)
    type(hex_result), intent(inout) :: r  !! new state, Love moments and sensitivities
    logical, intent(out) :: ok          !! false if no root was found
    logical, intent(out) :: done        !! the root has contact 2 open: r is the result
    real(wp) :: d0, kn, kt, mu, rr, c, s, d1, d2, n1, delta, t, a_old, lo, hi
    real(wp) :: inv_s, dd1, dd2, dn1, dtx, f, fp, stp, xi, tanb, inv_fp, f2
    real(wp) :: pn1(4), pd2(4), pt(4), fz(4), dn1z(4), dd2z(4), dtz(4), df2(4)
    integer :: it, reg
    logical :: side, seen_neg

    d0 = p%d0
    kn = p%kn
    kt = p%kt
    mu = p%mu
    ok = .true.
    done = .false.
    a_old = atan2(s0, c0)
    lo = atan2(l2, l1 - d0) - a_old                          ! alpha_b: d2 = 2 rg
    hi = pi - asin(min(1.0_wp, 0.5_wp*l2/d0)) - a_old       ! alpha_c: d1 = 2 rg
    ! f at alpha_b (exact geometry: d1 = |(l1 - d0, l2)|/2)
    rr = sqrt(l2*l2 + (l1 - d0)**2)
    c = (l1 - d0)/rr
    s = l2/rr
    d1 = 0.5_wp*rr
    delta = lo
    n1 = kn*(d0 - d1)
    call contact1_law(kt, mu, t0, d1, delta, c, s, n1, 0.0_wp, t, dtx, reg, side, xi, tanb)
    if (.not. (n1 > 0.0_wp .and. -n1*c - t*s > 0.0_wp)) return
    done = .true.

    seen_neg = .false.
    ! Safeguarded Newton on delta in (lo, hi), from alpha_old or the middle of the bracket.
    ok = .false.
    delta = 0.0_wp
    if (.not. (delta > lo .and. delta < hi)) delta = 0.5_wp*(lo + hi)
    inv_fp = -1.0_wp
    d2 = d0
    inv_s = 1.0_wp
    dd2 = 0.0_wp
    dn1 = 0.0_wp
    do it = 1, MAXIT
      call rotate_angle(c0, s0, delta, c, s)
      inv_s = 1.0_wp/s
      d1 = 0.5_wp*l2*inv_s
      d2 = l1 - 2.0_wp*d1*c
      if (.not. (s > 0.0_wp .and. d1 < d0)) then
        ! beyond alpha_c (round-off at the end of the bracket): contact 1 open
        hi = min(hi, delta)
        if (hi - lo <= TOL_ANGLE) then
          ! f > 0 up to alpha_c, where every force vanishes (T1 could not catch up with
          ! -N1 cot(alpha) before contact 1 opened): the hexagon opens, at alpha_c
          call open_at_alpha_c(p, l1, l2, r)
          ok = .true.
          return
        end if
        delta = 0.5_wp*(lo + hi)
        cycle
      end if
      n1 = kn*(d0 - d1)
      dd1 = -d1*c*inv_s             ! d d1 / d alpha
      dd2 = 2.0_wp*d1*inv_s         ! d d2 / d alpha
      dn1 = -kn*dd1
      call contact1_law(kt, mu, t0, d1, delta, c, s, n1, dn1, t, dtx, reg, side, xi, tanb)
      f = -n1*c - t*s               ! Eq. 14 with N2 = 0
      fp = -dn1*c + n1*s - dtx*s - t*c
      seen_neg = seen_neg .or. f <= 0.0_wp
      if (f > 0.0_wp) then
        lo = max(lo, delta)
      else
        hi = min(hi, delta)
      end if
      stp = 0.0_wp
      if (fp < 0.0_wp) stp = -f/fp
      if (f == 0.0_wp .or. (fp < 0.0_wp .and. abs(stp) <= TOL_ANGLE) .or. hi - lo <= TOL_ANGLE) then
        inv_fp = 1.0_wp/fp
        ! as in hex_solve: a collapsed bracket must be a root of Eq. 14. Where f stayed
        ! positive all the way to alpha_c (no f <= 0 seen), the forces vanish there: the
        ! hexagon opens at alpha_c (below); across a jump of f the solve fails.
        ok = abs(f) <= EQ14_TOL*max(n1, abs(t))
        if (.not. ok .and. .not. seen_neg) then
          call open_at_alpha_c(p, l1, l2, r)
          ok = .true.
          return
        end if
        exit
      end if
      if (fp < 0.0_wp .and. delta + stp > lo .and. delta + stp < hi) then
        delta = delta + stp
      else
        delta = 0.5_wp*(lo + hi)
      end if
    end do
    if (.not. ok) return

    r%c = c
    r%s = s
    r%t = t
    r%n1 = n1
    r%n2 = 0.0_wp
    r%d1 = d1
    r%d2 = d2
    r%regime = reg
    ! partial derivatives at fixed alpha with respect to z = (l1, l2, alpha_old, T_old), then
    ! the implicit function theorem on f(alpha; z) = 0 (N2 = 0 identically)
    pd2 = [1.0_wp, -c*inv_s, 0.0_wp, 0.0_wp]
    pn1 = [0.0_wp, -0.5_wp*kn*inv_s, 0.0_wp, 0.0_wp]
    if (side) then
      pt = tanb*pn1
    else if (reg == REGIME_STICK) then
      pt = [0.0_wp, 0.5_wp*kt*delta*inv_s, -kt*d1, 1.0_wp]
    else
      pt = xi*mu*pn1
    end if
    fz = -c*pn1 - s*pt
    r%da = -fz*inv_fp
    dtz = pt + dtx*r%da
    dn1z = pn1 + dn1*r%da
    dd2z = pd2 + dd2*r%da
    r%dt = dtz
    ! Love moments (s1 = 0: the axis grains are not pushed) and volume
    f2 = n1*s - t*c
    r%s1 = 0.0_wp
    r%ds1 = 0.0_wp
    r%s2 = 2.0_wp*f2*l2
    df2 = dn1z*s - dtz*c + (n1*c + t*s)*r%da
    r%ds2 = 2.0_wp*l2*df2
    r%ds2(2) = r%ds2(2) + 2.0_wp*f2
    r%v = 0.5_wp*p%h*l2*(l1 + d2)
    r%dv = 0.5_wp*p%h*l2*dd2z
    r%dv(1) = r%dv(1) + 0.5_wp*p%h*l2
    r%dv(2) = r%dv(2) + 0.5_wp*p%h*(l1 + d2)
  end subroutine hex_solve_open2

  !> The hexagon at alpha_c (beyond 90 deg, contact 1 just touching, contact 2 open): no force.
  pure subroutine open_at_alpha_c(p, l1, l2, r)
    type(hex_params), intent(in) :: p   !! contact constants
    real(wp), intent(in) :: l1, l2      !! hexagon length and width (length)
    type(hex_result), intent(inout) :: r  !! the open hexagon
    real(wp) :: dd2
    r%regime = REGIME_OPEN
    r%s = min(1.0_wp, 0.5_wp*l2/p%d0)
    r%c = -sqrt(max(0.0_wp, 1.0_wp - r%s**2))
    r%t = 0.0_wp
    r%n1 = 0.0_wp
    r%n2 = 0.0_wp
    r%dt = 0.0_wp
    r%da = 0.0_wp
    ! sin(alpha_c) = l2/(2 d0): d alpha_c / d l2 = 1/(2 d0 cos(alpha_c))
    if (r%c < 0.0_wp) r%da(2) = 0.5_wp/(p%d0*r%c)
    r%d1 = 0.5_wp*l2/r%s
    r%d2 = l1 - 2.0_wp*r%d1*r%c
    r%s1 = 0.0_wp
    r%s2 = 0.0_wp
    r%ds1 = 0.0_wp
    r%ds2 = 0.0_wp
    ! as open_hexagon: d2 = l1 - l2 cot(alpha), v = h l2 (l1 + d2)/2
    dd2 = 2.0_wp*r%d1/r%s
    r%v = 0.5_wp*p%h*l2*(l1 + r%d2)
    r%dv = 0.5_wp*p%h*l2*([1.0_wp, -r%c/r%s, 0.0_wp, 0.0_wp] + dd2*r%da)
    r%dv(1) = r%dv(1) + 0.5_wp*p%h*l2
    r%dv(2) = r%dv(2) + 0.5_wp*p%h*(l1 + r%d2)
  end subroutine open_at_alpha_c

  !> Tangential force of contact 1 at opening angle alpha = alpha_old + delta, as in hex_solve:
  !> the elastic trial of Eq. 19, the side-force limit, the Coulomb limit; with dT1/dalpha.
  pure subroutine contact1_law(kt, mu, t0, d1, delta, c, s, n1, dn1, t, dtx, reg, side, xi, tanb)
    real(wp), intent(in) :: kt, mu       !! tangential stiffness (force/length), tan(phi_g) (-)
    real(wp), intent(in) :: t0           !! T1 at the start of the step (force)
    real(wp), intent(in) :: d1, delta    !! branch length d1 (length), alpha - alpha_old (rad)
    real(wp), intent(in) :: c, s         !! cos, sin of alpha (-)
    real(wp), intent(in) :: n1, dn1      !! N1 (force) and dN1/dalpha (force/rad)
    real(wp), intent(out) :: t, dtx      !! T1 (force) and dT1/dalpha (force/rad)
    integer, intent(out) :: reg          !! REGIME_* of contact 1
    logical, intent(out) :: side         !! on the side-force limit
    real(wp), intent(out) :: xi, tanb    !! sign of the slide, tan(alpha) (side limit)
    real(wp) :: tt
    tt = t0 + kt*d1*delta
    xi = sign(1.0_wp, tt)
    tanb = 0.0_wp
    side = tt*c > n1*s .and. s < mu*abs(c)
    if (side) then
      tanb = s/c
      reg = merge(REGIME_SLIP_POS, REGIME_SLIP_NEG, c > 0.0_wp)
      t = n1*tanb
      dtx = dn1*tanb + n1/(c*c)
    else if (abs(tt) <= mu*n1) then
      reg = REGIME_STICK
      t = tt
      dtx = kt*(d1 - delta*d1*c/s)     ! d(kt d1 delta)/dalpha, d d1/dalpha = -d1 cot(alpha)
    else
      reg = merge(REGIME_SLIP_POS, REGIME_SLIP_NEG, xi > 0.0_wp)
      t = xi*mu*n1
      dtx = xi*mu*dn1
    end if
  end subroutine contact1_law

  !> The exact bracket (alpha_a, alpha_b) of the closed region, as changes from alpha_old.
  pure subroutine closed_bracket(l1, l2, d0, c0, s0, lo, hi)
    real(wp), intent(in) :: l1, l2, d0, c0, s0
    real(wp), intent(inout) :: lo, hi
    real(wp) :: a_old
    a_old = atan2(s0, c0)
    lo = max(lo, asin(min(1.0_wp, 0.5_wp*l2/d0)) - a_old)   ! d1(alpha_a) = 2 rg
    hi = min(hi, atan2(l2, l1 - d0) - a_old)                 ! d2(alpha_b) = 2 rg
  end subroutine closed_bracket

  !> A hexagon with an open contact carries no force; alpha is the point of the mechanism
  !> interval [alpha_b, alpha_a] nearest to alpha_old ([choice], see the module header).
  pure subroutine open_hexagon(p, l1, l2, c0, s0, r)
    type(hex_params), intent(in) :: p
    real(wp), intent(in) :: l1, l2, c0, s0
    type(hex_result), intent(out) :: r
    real(wp) :: d0, d1, d2, rr, dd2, inv_s
    real(wp) :: dd2z(4)

    d0 = p%d0
    r%regime = REGIME_OPEN
    r%t = 0.0_wp
    r%n1 = 0.0_wp
    r%n2 = 0.0_wp
    r%dt = 0.0_wp
    inv_s = 1.0_wp/s0
    d1 = 0.5_wp*l2*inv_s
    d2 = l1 - 2.0_wp*d1*c0
    if (d2 < d0) then
      ! alpha_old < alpha_b: move to alpha_b, where contact 2 just touches
      rr = sqrt(l2*l2 + (l1 - d0)**2)
      r%s = l2/rr
      r%c = (l1 - d0)/rr
      r%da = [-l2/rr**2, (l1 - d0)/rr**2, 0.0_wp, 0.0_wp]
      inv_s = 1.0_wp/r%s
      d1 = 0.5_wp*l2*inv_s
      d2 = l1 - 2.0_wp*d1*r%c
    else if (d1 < d0) then
      ! alpha_old > alpha_a: move to alpha_a, where contact 1 just touches
      r%s = min(1.0_wp, 0.5_wp*l2/d0)
      r%c = sqrt(max(0.0_wp, 1.0_wp - r%s**2))
      if (r%c > 0.0_wp) then
        r%da = [0.0_wp, 0.5_wp/(d0*r%c), 0.0_wp, 0.0_wp]
      else
        r%da = 0.0_wp
      end if
      inv_s = 1.0_wp/r%s
      d1 = 0.5_wp*l2*inv_s
      d2 = l1 - 2.0_wp*d1*r%c
    else
      r%c = c0
      r%s = s0
      r%da = [0.0_wp, 0.0_wp, 1.0_wp, 0.0_wp]
    end if
    r%d1 = d1
    r%d2 = d2
    r%s1 = 0.0_wp
    r%s2 = 0.0_wp
    r%ds1 = 0.0_wp
    r%ds2 = 0.0_wp
    ! d2 = l1 - l2 cot(alpha): partials (1, -cot, 0, 0) plus (l2 / sin^2 = 2 d1 / sin) d alpha
    dd2 = 2.0_wp*d1*inv_s
    dd2z = [1.0_wp, -r%c*inv_s, 0.0_wp, 0.0_wp] + dd2*r%da
    r%v = 0.5_wp*p%h*l2*(l1 + d2)
    r%dv = 0.5_wp*p%h*l2*dd2z
    r%dv(1) = r%dv(1) + 0.5_wp*p%h*l2
    r%dv(2) = r%dv(2) + 0.5_wp*p%h*(l1 + d2)
  end subroutine open_hexagon

  !> REGIME_* of a stored hexagon state (for reports such as hmod_physics:hmodel_fabric; not used
  !> by the solves, which know their regime): open if contact 1 carries no force (the hexagon
  !> carries nothing; with contact 2 open alone it carries F2, module header), sliding on
  !> the side-force limit (F2 = 0 within a relative 1e-12, where it is tighter than Coulomb) or
  !> on the Coulomb limit (|T1| = tan(phi_g) N1 within 1e-12), else sticking.
  pure elemental integer function hex_regime(mu, c, s, n1, n2, t1)
    real(wp), intent(in) :: mu        !! tan(phi_g) (-)
    real(wp), intent(in) :: c, s      !! cos, sin of alpha (-)
    real(wp), intent(in) :: n1, n2    !! normal forces (force)
    real(wp), intent(in) :: t1        !! tangential force of contact 1 (force)
    if (n1 <= 0.0_wp) then
      hex_regime = REGIME_OPEN
    else if (t1*c >= n1*s*(1.0_wp - 1.0e-12_wp) .and. s < mu*abs(c)) then
      hex_regime = merge(REGIME_SLIP_POS, REGIME_SLIP_NEG, c > 0.0_wp)
    else if (abs(t1) >= mu*n1*(1.0_wp - 1.0e-12_wp)) then
      hex_regime = merge(REGIME_SLIP_POS, REGIME_SLIP_NEG, t1 > 0.0_wp)
    else
      hex_regime = REGIME_STICK
    end if
  end function hex_regime

  !> Forces and lengths of a hexagon at opening angle alpha carrying the principal stresses
  !> s1 (along n) and s2 (along t). Solves Eq. 14 and Eqs 22-23 for N1, T1, N2 with the
  !> overlaps d = 2 rg - N/kn by fixed-point iteration (contraction factor N/(kn rg), tiny).
  !> `ok` is false if the forces are not admissible (N <= 0, |T1| > tan(phi_g) N1, or a tensile
  !> side force F2 = N1 sin(alpha) - T1 cos(alpha) < 0, i.e. T1 > N1 tan(alpha) for alpha below
  !> 90 deg: the side-force limit of hex_solve); then `ratio` = |T1|/N1 tells by how much, and
  !> `side` is true when the side-force limit, not Coulomb, is what the state violates (a
  !> Coulomb violation is reported as such even where both are violated).
  pure subroutine hex_init(p, c, s, s1, s2, t, l1, l2, ok, ratio, side, d1_start, d2_start, nit)
    type(hex_params), intent(in) :: p   !! contact constants
    real(wp), intent(in) :: c, s        !! cos, sin of alpha_0 (-)
    real(wp), intent(in) :: s1, s2      !! hexagon stresses along n and t, compression > 0
    real(wp), intent(out) :: t          !! T1 (force)
    real(wp), intent(out) :: l1, l2     !! hexagon length and width (length)
    logical, intent(out) :: ok          !! forces admissible
    real(wp), intent(out) :: ratio      !! |T1| / N1 (-)
    logical, intent(out), optional :: side  !! refused for a tensile side force (F2 < 0)
    !> the fixed point's start (branch lengths, length; default d0, just touching) and its
    !> largest number of iterations (default 50): a caller that solves for the angle at the
    !> same time (hmod_physics:loaded_birth) takes one step at a time from the last one; a
    !> step that has not settled returns ok = .false., ratio = -1 and l1, l2 of the step
    real(wp), intent(in), optional :: d1_start, d2_start
    integer, intent(in), optional :: nit
    real(wp) :: d1, d2, v, n1, n2, f2
    integer :: it, nmax
    logical :: conv, sideko
    d1 = p%d0
    d2 = p%d0
    if (present(d1_start)) d1 = d1_start
    if (present(d2_start)) d2 = d2_start
    nmax = 50
    if (present(nit)) nmax = nit
    n1 = 0.0_wp
    conv = .false.
    do it = 1, nmax
      l1 = d2 + 2.0_wp*d1*c
      l2 = 2.0_wp*d1*s
      v = 0.5_wp*p%h*l2*(l1 + d2)
      n2 = v*s1/(2.0_wp*l1)
      f2 = v*s2/(2.0_wp*l2)
      n1 = c*n2 + s*f2      ! inverse of N2 = N1 c + T1 s, F2 = N1 s - T1 c
      t = s*n2 - c*f2
      ! settled to round-off: a tolerance below one ulp of d0 (1e-16 d0 before) let the
      ! fixed point alternate between neighbouring doubles and refused about 1 % of
      ! admissible initial stresses as "not settled"
      conv = abs((p%d0 - n1/p%kn) - d1) <= 4.0_wp*epsilon(1.0_wp)*p%d0 .and. &
             abs((p%d0 - n2/p%kn) - d2) <= 4.0_wp*epsilon(1.0_wp)*p%d0
      if (conv) exit
      d1 = p%d0 - n1/p%kn
      d2 = p%d0 - n2/p%kn
    end do
    l1 = d2 + 2.0_wp*d1*c
    l2 = 2.0_wp*d1*s
    ratio = huge(1.0_wp)
    if (n1 > 0.0_wp) ratio = abs(t)/n1
    ok = n1 > 0.0_wp .and. n2 > 0.0_wp .and. ratio <= p%mu*(1.0_wp + 1.0e-12_wp)
    ! side force F2 (= v s2/(2 l2) = N1 s - T1 c): a hexagon cannot hold it tensile; with
    ! tan(alpha_0) >= tan(phi_g) Coulomb already refuses every F2 < 0
    sideko = ok .and. f2 < -1.0e-12_wp*n1
    if (sideko) ok = .false.
    if (.not. conv) then
      ! the overlaps did not settle: the forces are not small against kn rg (too soft a
      ! contact for this stress); ratio < 0 tells the caller
      ok = .false.
      sideko = .false.
      ratio = -1.0_wp
    end if
    if (present(side)) side = sideko
    if (ok .and. abs(t) > p%mu*n1) t = sign(p%mu*n1, t)
    ! within round-off of the side-force limit: onto it (F2 = 0), as onto the Coulomb limit
    if (ok .and. f2 < 0.0_wp) t = n1*s/c
  end subroutine hex_init

end module hmod_hexagon
