!> Status codes returned by every kernel entry. The caller decides what to do with them:
!> the UMAT turns recoverable ones into a PNEWDT cutback and prints fatal ones, Python raises.
!> Messages are built in hm_material (which knows the PROPS and STATEV names).
module hm_status
  implicit none
  private

  integer, parameter, public :: HM_OK = 0

  ! Recoverable: the increment was refused, stress and state are unchanged; cut the step back.
  integer, parameter, public :: HM_ERR_NONFINITE_STRAIN = 10      !! NaN or Inf in the strain increment
  integer, parameter, public :: HM_ERR_INCREMENT_TOO_LARGE = 11   !! |deps| above DE_MAX
  integer, parameter, public :: HM_ERR_NO_CONVERGENCE = 12        !! a hexagon solve failed

  ! Fatal: configuration or input errors; retrying with a smaller step cannot help.
  integer, parameter, public :: HM_ERR_NPROPS = 20                !! too few PROPS
  integer, parameter, public :: HM_ERR_BAD_MODEL = 21             !! unknown model id in PROPS(1)
  integer, parameter, public :: HM_ERR_BAD_PARAMETER = 22         !! a PROPS value out of range
  integer, parameter, public :: HM_ERR_NSTATV = 23                !! too few state variables
  integer, parameter, public :: HM_ERR_NTENS = 24                 !! unsupported NTENS/NDI/NSHR
  integer, parameter, public :: HM_ERR_INADMISSIBLE_INITIAL = 25  !! initial forces violate Coulomb
  integer, parameter, public :: HM_ERR_INITIAL_STRESS = 26        !! initial stress not compressive
  integer, parameter, public :: HM_ERR_OUT_OF_PLANE = 27          !! 2D model given out-of-plane strain
  integer, parameter, public :: HM_ERR_STATE = 28                 !! STATEV inconsistent or corrupt
  integer, parameter, public :: HM_ERR_STIFFNESS_RANGE = 29       !! overlaps not representable

  public :: hm_status_recoverable, hm_status_name

contains

  !> True when a smaller increment may succeed (the host should cut the time step back).
  pure logical function hm_status_recoverable(status)
    integer, intent(in) :: status  !! a code from this module
    hm_status_recoverable = status >= 10 .and. status < 20
  end function hm_status_recoverable

  !> Short name of a status code ('OK', 'NSTATV', ...), used to pick exception classes.
  pure function hm_status_name(status) result(name)
    integer, intent(in) :: status  !! a code from this module
    character(len=24) :: name
    select case (status)
    case (HM_OK); name = 'OK'
    case (HM_ERR_NONFINITE_STRAIN); name = 'NONFINITE_STRAIN'
    case (HM_ERR_INCREMENT_TOO_LARGE); name = 'INCREMENT_TOO_LARGE'
    case (HM_ERR_NO_CONVERGENCE); name = 'NO_CONVERGENCE'
    case (HM_ERR_NPROPS); name = 'NPROPS'
    case (HM_ERR_BAD_MODEL); name = 'BAD_MODEL'
    case (HM_ERR_BAD_PARAMETER); name = 'BAD_PARAMETER'
    case (HM_ERR_NSTATV); name = 'NSTATV'
    case (HM_ERR_NTENS); name = 'NTENS'
    case (HM_ERR_INADMISSIBLE_INITIAL); name = 'INADMISSIBLE_INITIAL'
    case (HM_ERR_INITIAL_STRESS); name = 'INITIAL_STRESS'
    case (HM_ERR_OUT_OF_PLANE); name = 'OUT_OF_PLANE'
    case (HM_ERR_STATE); name = 'STATE'
    case (HM_ERR_STIFFNESS_RANGE); name = 'STIFFNESS_RANGE'
    case default; name = 'UNKNOWN'
    end select
  end function hm_status_name

end module hm_status
