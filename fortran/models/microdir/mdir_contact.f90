!> One contact direction of the microdirectional model (paper section 2.1, Eqs 4-5): its finite
!> incremental response to a prescribed relative displacement, with the sensitivities needed for
!> the consistent tangent. Pure, no state of its own.
!>
!> Variables are scaled by the stress scale of the model so that they carry stress units:
!>     g = 2 r_g N_v F   (directional force, stress),   v = u / (2 r_g)   (strain),
!> with N_v the number of contacts per unit volume. Then Eq. 4 reads dv = deps . n, and Eq. 5
!> becomes dg_n = E_n dv_n, dg_t = E_t dv_t with E_n = kn (2 r_g)^2 N_v, E_t = kt (2 r_g)^2 N_v
!> (see mdir_physics for the contact density factor DENS = (2 r_g)^2 N_v).
!>
!> Normal part (Eq. 5a), compression positive: gn <- gn + E_n dv_n, integrated exactly, so gn is
!> E_n times the accumulated overlap. A negative gn is a gap: the contact is open and carries no
!> force (compression only); it closes again when the overlap returns positive [choice].
!> Tangential part (Eq. 5b), in a fixed orthonormal basis (t1, t2) of the contact plane:
!>     gt* = gt + E_t dv_t  (elastic predictor),
!>     gt  = min(|gt*|, tan(phi_g) gn) gt*/|gt*|  (vector Coulomb projection, on the end-of-step
!>           normal force gn = gn_old + E_n dv_n, as Eq. 5b writes it),
!> and gt = 0 while the contact is open (it restarts from zero when it closes).
module mdir_contact
  use hm_kinds, only: wp
  implicit none
  private

  integer, parameter, public :: CONTACT_STICK = 0   !! closed, tangential force inside the cone
  integer, parameter, public :: CONTACT_SLIDE = 1   !! closed, on the Coulomb limit (sliding)
  integer, parameter, public :: CONTACT_OPEN = 2    !! open (gap): no force

  !> Scaled contact constants of one direction.
  type, public :: contact_params
    real(wp) :: en = 0.0_wp   !! normal stiffness E_n = kn DENS (stress)
    real(wp) :: et = 0.0_wp   !! tangential stiffness E_t = kt DENS (stress)
    real(wp) :: mu = 0.0_wp   !! tan(phi_g)
  end type contact_params

  public :: contact_steps

contains

  !> One increment of every direction k = 1..n (structure of arrays: a column a component, one
  !> loop over the directions that vectorises): from the states z(k, :) = (gn, gt1, gt2) and
  !> the increments dv(k, :) = (dv_n, dv_t1, dv_t2), the new states zn(k, :), their regimes and
  !> the Jacobians (exact, away from regime switches), which have the same form in every regime:
  !>     d zn / d z  = [1 0 0; c1 m11 m12; c2 m12 m22],
  !>     d zn / d dv = [E_n 0 0; c1 E_n, E_t m11, E_t m12; c2 E_n, E_t m12, E_t m22],
  !> jac(k, :) = (c1, c2, m11, m12, m22): open (0, 0, 0, 0, 0), stick (0, 0, 1, 0, 1), slide
  !> c = mu u and m = r (I - u u^T), with u = gt*/|gt*| and r = mu gn/|gt*| (Eq. 5b).
  pure subroutine contact_steps(cp, n, z, dv, zn, regime, jac)
    type(contact_params), intent(in) :: cp   !! constants
    integer, intent(in) :: n                 !! number of directions
    real(wp), intent(in) :: z(n, 3)          !! old states (gn, gt1, gt2) (stress)
    real(wp), intent(in) :: dv(n, 3)         !! increments (dv_n, dv_t1, dv_t2) (-)
    real(wp), intent(out) :: zn(n, 3)        !! new states (stress)
    integer, intent(out) :: regime(n)        !! CONTACT_* of the new states
    real(wp), intent(out) :: jac(n, 5)       !! (c1, c2, m11, m12, m22) (-)
    real(wp) :: gn, ts1, ts2, tn, lim, r, u1, u2, tq, fs, fk, fc, w1, w2
    integer :: k

    ! (distinct arrays: no dependence between the directions)
    !GCC$ ivdep
    do k = 1, n
      gn = z(k, 1) + cp%en*dv(k, 1)                  ! Eq. 5a
      ts1 = z(k, 2) + cp%et*dv(k, 2)                 ! elastic predictor
      ts2 = z(k, 3) + cp%et*dv(k, 3)
      tn = sqrt(ts1*ts1 + ts2*ts2)
      lim = cp%mu*gn                                 ! Coulomb limit on the end-of-step gn
      ! Eq. 5b, projection onto the Coulomb circle of radius mu gn, and its derivatives
      ! d gt / d gn = mu u, d gt / d ts = r (I - u u^T), used when sliding (tq = tn then). Every
      ! lane computes them with |u|, |r| <= 1 (no lane raises a flag), and the regimes select
      ! by factors 0 and 1 (exact: a loop without branches, which vectorises)
      tq = max(tn, abs(lim), tiny(1.0_wp))
      u1 = ts1/tq
      u2 = ts2/tq
      r = lim/tq
      ! closed: fc = 1 (gn > 0; gn = +0 counts as closed with no force, the same forces as
      ! open); sticking: fk = 1 (|gt*| <= mu gn); sliding: fs = 1 (sign, not a test: no branch)
      fc = 0.5_wp - sign(0.5_wp, -gn)
      fk = fc*(0.5_wp + sign(0.5_wp, lim - tn))
      fs = fc - fk
      zn(k, 1) = gn
      zn(k, 2) = fk*ts1 + fs*(lim*u1)
      zn(k, 3) = fk*ts2 + fs*(lim*u2)
      regime(k) = CONTACT_OPEN - int(fc)*(CONTACT_OPEN - CONTACT_SLIDE) - int(fk)*(CONTACT_SLIDE - CONTACT_STICK)
      jac(k, 1) = fs*(cp%mu*u1)
      jac(k, 2) = fs*(cp%mu*u2)
      w1 = 1.0_wp - u1*u1
      w2 = 1.0_wp - u2*u2
      jac(k, 3) = fs*(r*w1) + fk
      jac(k, 4) = fs*(-r*u1*u2)
      jac(k, 5) = fs*(r*w2) + fk
    end do
  end subroutine contact_steps

end module mdir_contact
