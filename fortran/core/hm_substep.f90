!> Sub-stepping shared by every model: how many equal sub-increments a strain increment is
!> split into. One rule for all models: the largest principal magnitude of the increment divided
!> by DE_SUB, rounded up, at least 1. A relative slack of 1e-9 keeps an increment of exactly
!> DE_SUB in one sub-increment despite round-off in its magnitude. The count never exceeds
!> MAX_SUB: PROPS validation (hm_checks:substeps_ok) refuses DE_SUB below DE_MAX/MAX_SUB, and increments
!> above DE_MAX are refused before any update, so the clamp below never changes a count.
module hm_substep
  use hm_kinds, only: wp
  implicit none
  private

  !> Largest number of sub-increments of one call. It bounds the cost of a call (MAX_SUB times
  !> the per-direction work) and, with DE_MAX, the smallest DE_SUB accepted.
  integer, parameter, public :: MAX_SUB = 10000
  !> Relative slack of the rounding up (see above).
  real(wp), parameter, public :: SUB_SLACK = 1.0e-9_wp

  public :: substep_count

contains

  !> Sub-increments for an increment of largest principal magnitude emax.
  pure integer function substep_count(emax, de_sub)
    real(wp), intent(in) :: emax    !! largest principal magnitude of the increment (-)
    real(wp), intent(in) :: de_sub  !! largest sub-increment, > 0 (-)
    ! clamped in real arithmetic first: no integer overflow whatever the arguments
    substep_count = max(1, ceiling(min(real(MAX_SUB, wp), emax/de_sub*(1.0_wp - SUB_SLACK))))
  end function substep_count

end module hm_substep
