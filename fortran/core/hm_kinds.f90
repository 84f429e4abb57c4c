!> Working precision and the few numerical constants shared by the kernel.
module hm_kinds
  use, intrinsic :: iso_fortran_env, only: real64
  implicit none
  private

  integer, parameter, public :: wp = real64            !! working precision (IEEE double)
  real(wp), parameter, public :: pi = 3.14159265358979323846264338327950288_wp
  real(wp), parameter, public :: deg = pi/180.0_wp     !! one degree in radians

  public :: finite

contains

  !> True when x is neither NaN nor +-Inf. A plain comparison, not ieee_is_finite: using the
  !> intrinsic module ieee_arithmetic makes gfortran save and restore the floating-point
  !> environment on every call of a procedure that uses it, a measurable cost per UMAT call.
  pure elemental logical function finite(x)
    real(wp), intent(in) :: x  !! any value
    finite = abs(x) <= huge(x)
  end function finite
end module hm_kinds
