!> One contact direction of the microdirectional model (paper section 2.1, Eqs 4-5): its finite
!> incremental response to a prescribed relative displacement, with the sensitivities needed for
!> the consistent tangent. Pure, scalar, no state of its own.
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

  public :: contact_step

contains

  !> One increment dv = (dv_n, dv_t1, dv_t2) of one contact direction, from the state
  !> z = (gn, gt1, gt2). Returns the new state, its regime and the Jacobians
  !> dzdz = d z_new / d z_old and dzdv = d z_new / d dv (exact, away from regime switches).
  pure subroutine contact_step(cp, z, dv, znew, regime, dzdz, dzdv)
    type(contact_params), intent(in) :: cp   !! constants
    real(wp), intent(in) :: z(3)             !! old state (gn, gt1, gt2) (stress)
    real(wp), intent(in) :: dv(3)            !! increment (dv_n, dv_t1, dv_t2) (-)
    real(wp), intent(out) :: znew(3)         !! new state (stress)
    integer, intent(out) :: regime           !! CONTACT_* of the new state
    real(wp), intent(out) :: dzdz(3, 3)      !! d znew / d z (-)
    real(wp), intent(out) :: dzdv(3, 3)      !! d znew / d dv (stress)
    real(wp) :: gn, ts(2), tn, lim, r, u(2)

    dzdz = 0.0_wp
    dzdv = 0.0_wp
    gn = z(1) + cp%en*dv(1)                  ! Eq. 5a
    znew(1) = gn
    dzdz(1, 1) = 1.0_wp
    dzdv(1, 1) = cp%en
    if (.not. (gn > 0.0_wp)) then            ! open: no tangential force
      znew(2:3) = 0.0_wp
      regime = CONTACT_OPEN
      return
    end if
    ts = z(2:3) + cp%et*dv(2:3)              ! elastic predictor
    tn = sqrt(ts(1)*ts(1) + ts(2)*ts(2))
    lim = cp%mu*gn                           ! Coulomb limit on the end-of-step normal force
    if (tn <= lim) then
      znew(2:3) = ts
      regime = CONTACT_STICK
      dzdz(2, 2) = 1.0_wp
      dzdz(3, 3) = 1.0_wp
      dzdv(2, 2) = cp%et
      dzdv(3, 3) = cp%et
      return
    end if
    ! Eq. 5b: projection onto the Coulomb circle of radius mu gn
    regime = CONTACT_SLIDE
    u = ts/tn
    znew(2:3) = lim*u
    r = lim/tn
    ! d gt / d ts = r (I - u u^T);  d gt / d gn = mu u
    dzdz(2, 2) = r*(1.0_wp - u(1)*u(1))
    dzdz(2, 3) = -r*u(1)*u(2)
    dzdz(3, 2) = dzdz(2, 3)
    dzdz(3, 3) = r*(1.0_wp - u(2)*u(2))
    dzdv(2:3, 2:3) = cp%et*dzdz(2:3, 2:3)
    dzdz(2:3, 1) = cp%mu*u
    dzdv(2:3, 1) = cp%mu*u*cp%en
  end subroutine contact_step

end module mdir_contact
