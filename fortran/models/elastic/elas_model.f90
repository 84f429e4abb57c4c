!> Isotropic linear elasticity (MODEL = 0): the smallest model behind the contract
!> (material/hm_contract). It is no soil model: it proves the contract (one folder, one registry
!> line) and gives every host an analytic answer, sigma = sigma_0 + D deps with
!>     D = lambda 1 (x) 1 + 2 G I (Voigt, engineering shear: the shear rows are G),
!>     G = E/(2 (1 + nu)), lambda = E nu/((1 + nu)(1 - 2 nu)).
!> Compression positive inside, like every model; tension is carried (no soil here).
!>
!> | PROPS | name  | unit   | meaning                                          | range     |
!> |-------|-------|--------|--------------------------------------------------|-----------|
!> | 1     | MODEL | -      | model id: 0 = isotropic linear elasticity        | 0         |
!> | 2     | E     | stress | Young's modulus                                  | > 0       |
!> | 3     | NU    | -      | Poisson's ratio                                  | (-1, 0.5) |
!> | 4     | P0    | stress | initial isotropic pressure (used if STRESS = 0)  | >= 0      |
!>
!> STATEV: the common header only (INIT, MODEL, NDIR = 0; material/hm_checks), NSTATV = 3.
!> [choice] The largest accepted strain increment is fixed at DE_MAX_MAX (1): the update is
!> exact for any increment, the bound only keeps the contract's "small strain" meaning.
module elas_model
  use hm_kinds, only: wp, finite
  use hm_status, only: HM_OK, HM_ERR_BAD_PARAMETER, HM_ERR_INITIAL_STRESS, HM_ERR_NO_CONVERGENCE, &
                       HM_ERR_STATE
  use hm_text, only: num
  use hm_tensor, only: strain_emax
  use hm_checks, only: HM_MSG_LEN, PROP_NAME_LEN, PROP_UNIT_LEN, PROP_DESC_LEN, STATE_NAME_LEN, &
                       STATE_UNIT_LEN, STATE_DESC_LEN, RANGE_LEN, S_INIT, S_MODEL, S_NDIR, &
                       DE_MAX_MAX, check_model_props, check_call, params_info, state_message, &
                       table_row
  use hm_contract, only: material_model, model_info
  implicit none
  private

  integer, parameter, public :: ELAS_ID = 0        !! model id
  integer, parameter, public :: EP_MODEL = 1, EP_E = 2, EP_NU = 3, EP_P0 = 4
  integer, parameter, public :: ELAS_NPROPS = 4    !! PROPS entries read
  integer, parameter, public :: ELAS_NSTATV = 3    !! the common header

  character(len=PROP_NAME_LEN), parameter :: names(ELAS_NPROPS) = &
       [character(len=PROP_NAME_LEN) :: 'MODEL', 'E', 'NU', 'P0']
  character(len=PROP_UNIT_LEN), parameter :: units(ELAS_NPROPS) = &
       [character(len=PROP_UNIT_LEN) :: '-', 'stress', '-', 'stress']
  character(len=PROP_DESC_LEN), parameter :: descs(ELAS_NPROPS) = [character(len=PROP_DESC_LEN) :: &
       'model id: 0 = isotropic linear elasticity', 'Young''s modulus E, > 0', &
       'Poisson''s ratio nu, in (-1, 0.5)', &
       'initial isotropic pressure, compression positive (used if STRESS = 0), >= 0']
  character(len=STATE_NAME_LEN), parameter :: snames(ELAS_NSTATV) = &
       [character(len=STATE_NAME_LEN) :: 'INIT', 'MODEL', 'NDIR']
  character(len=STATE_UNIT_LEN), parameter :: sunits(ELAS_NSTATV) = &
       [character(len=STATE_UNIT_LEN) :: '-', '-', '-']
  character(len=STATE_DESC_LEN), parameter :: sdescs(ELAS_NSTATV) = [character(len=STATE_DESC_LEN) :: &
       '0 before the first call, 1 once initialised', 'model id the state was made for (0)', &
       'direction count (0: the model has none)']

  !> Isotropic linear elasticity (hm_contract).
  type, extends(material_model), public :: elas_material
  contains
    procedure, nopass :: info => elas_info
    procedure, nopass :: prop_info => elas_prop_info
    procedure, nopass :: check_props => elas_check_props
    procedure, nopass :: state_info => elas_state_info
    procedure, nopass :: update => elas_update
    procedure, nopass :: message => elas_message
    procedure, nopass :: prop_range => elas_prop_range
  end type elas_material

  public :: elastic_stiffness

contains

  !> Id, title and sizes (hm_contract).
  pure function elas_info() result(mi)
    type(model_info) :: mi
    mi = model_info(id=ELAS_ID, name='isotropic linear elasticity', &
                    title='isotropic linear elasticity (3D)', nprops_min=ELAS_NPROPS, &
                    nprops_max=ELAS_NPROPS, nprops_host=ELAS_NPROPS, nheader=ELAS_NSTATV, &
                    nstatv_rule='3')
  end function elas_info

  !> Name, unit and meaning of PROPS(i).
  pure subroutine elas_prop_info(i, name, unit, desc)
    integer, intent(in) :: i                              !! PROPS index
    character(len=PROP_NAME_LEN), intent(out) :: name     !! name
    character(len=PROP_UNIT_LEN), intent(out) :: unit     !! unit
    character(len=PROP_DESC_LEN), intent(out) :: desc     !! meaning and range
    call table_row(i, names, units, descs, name, unit, desc)
  end subroutine elas_prop_info

  !> Name, unit and meaning of STATEV(i).
  pure subroutine elas_state_info(i, ndir, ncoh, name, unit, desc)
    integer, intent(in) :: i, ndir, ncoh                   !! index, layout (none here)
    character(len=STATE_NAME_LEN), intent(out) :: name     !! name
    character(len=STATE_UNIT_LEN), intent(out) :: unit     !! unit
    character(len=STATE_DESC_LEN), intent(out) :: desc     !! meaning
    call table_row(i, snames, sunits, sdescs, name, unit, desc)
    if (ndir /= 0 .or. ncoh /= 1) name = ''   ! (no other layout)
  end subroutine elas_state_info

  !> Validate PROPS: E, NU, P0 and the index of the first bad one.
  pure subroutine elas_params(props, e, nu, p0, status, bad)
    real(wp), intent(in) :: props(:)   !! PROPS
    real(wp), intent(out) :: e, nu, p0 !! Young's modulus, Poisson's ratio, initial pressure
    integer, intent(out) :: status     !! HM_OK or a configuration error
    integer, intent(out) :: bad        !! offending PROPS index (0 if none)
    e = 0.0_wp
    nu = 0.0_wp
    p0 = 0.0_wp
    call check_model_props(props, ELAS_ID, ELAS_NPROPS, status, bad)
    if (status /= HM_OK) return
    status = HM_ERR_BAD_PARAMETER
    bad = EP_E;  if (.not. props(EP_E) > 0.0_wp) return
    bad = EP_NU; if (.not. (props(EP_NU) > -1.0_wp .and. props(EP_NU) < 0.5_wp)) return
    bad = EP_P0; if (.not. props(EP_P0) >= 0.0_wp) return
    bad = 0
    status = HM_OK
    e = props(EP_E)
    nu = props(EP_NU)
    p0 = props(EP_P0)
  end subroutine elas_params

  !> PROPS of this model: their STATEV layout (hm_contract).
  pure subroutine elas_check_props(props, nstatv, ndir, ncoh, status, info)
    real(wp), intent(in) :: props(:)   !! PROPS
    integer, intent(out) :: nstatv     !! state variables needed (0 if invalid)
    integer, intent(out) :: ndir       !! directions: 0
    integer, intent(out) :: ncoh       !! 1
    integer, intent(out) :: status     !! HM_OK or a configuration error
    real(wp), intent(out) :: info(4)   !! details for the message
    real(wp) :: e, nu, p0
    integer :: bad
    call elas_params(props, e, nu, p0, status, bad)
    info = params_info(props, status, bad, ELAS_NPROPS)
    nstatv = 0
    if (status == HM_OK) nstatv = ELAS_NSTATV
    ndir = 0
    ncoh = 1
  end subroutine elas_check_props

  !> The isotropic stiffness D (Voigt, engineering shear).
  pure function elastic_stiffness(e, nu) result(d)
    real(wp), intent(in) :: e    !! Young's modulus (stress)
    real(wp), intent(in) :: nu   !! Poisson's ratio (-)
    real(wp) :: d(6, 6)
    real(wp) :: g, lam
    integer :: i
    g = e/(2.0_wp*(1.0_wp + nu))
    lam = e*nu/((1.0_wp + nu)*(1.0_wp - 2.0_wp*nu))
    d = 0.0_wp
    d(1:3, 1:3) = lam
    do i = 1, 3
      d(i, i) = lam + 2.0_wp*g
      d(i + 3, i + 3) = g
    end do
  end function elastic_stiffness

  !> One update (hm_contract): sigma = sigma_0 + D deps, exact for any increment.
  pure subroutine elas_update(props, statev, sig, deps, ddsdde, nsub, status, info, sig_start)
    real(wp), intent(in) :: props(:)         !! PROPS
    real(wp), intent(inout) :: statev(:)     !! STATEV
    real(wp), intent(inout) :: sig(6)        !! stress, compression positive
    real(wp), intent(in) :: deps(6)          !! strain increment, compression positive
    real(wp), intent(out) :: ddsdde(6, 6)    !! D
    integer, intent(out) :: nsub             !! 1
    integer, intent(out) :: status           !! HM_OK or an HM_ERR_* code
    real(wp), intent(out) :: info(4)         !! details for the message
    real(wp), intent(out) :: sig_start(6)    !! stress at the start (the initial state first)
    real(wp) :: e, nu, p0, s0(6), s(6), d(6, 6), emax
    integer :: bad
    logical :: first

    sig_start = sig
    ddsdde = 0.0_wp
    nsub = 0
    call elas_params(props, e, nu, p0, status, bad)
    info = params_info(props, status, bad, ELAS_NPROPS)
    if (status /= HM_OK) return
    emax = 0.0_wp
    if (all(finite(deps))) emax = strain_emax(deps)
    call check_call(statev, ELAS_NSTATV, ELAS_ID, 0, deps, emax, DE_MAX_MAX, first, status, info)
    if (status /= HM_OK) return
    s0 = sig
    if (first) then
      if (.not. all(finite(sig))) then
        status = HM_ERR_INITIAL_STRESS
        info(1:3) = sig(1:3)
        return
      end if
      if (all(sig == 0.0_wp)) s0 = [p0, p0, p0, 0.0_wp, 0.0_wp, 0.0_wp]
    end if
    d = elastic_stiffness(e, nu)
    s = s0 + matmul(d, deps)
    if (.not. (all(finite(s)) .and. all(finite(d)))) then
      status = HM_ERR_NO_CONVERGENCE
      info = 0.0_wp
      return
    end if
    sig_start = s0
    sig = s
    ddsdde = d
    nsub = 1
    statev(S_INIT) = 1.0_wp
    statev(S_MODEL) = real(ELAS_ID, wp)
    statev(S_NDIR) = 0.0_wp
    status = HM_OK
  end subroutine elas_update

  !> Messages of this model (hm_contract).
  function elas_message(status, info, props) result(msg)
    integer, intent(in) :: status      !! HM_* code
    real(wp), intent(in) :: info(4)    !! details returned with it
    real(wp), intent(in) :: props(:)   !! PROPS of the call
    character(len=HM_MSG_LEN) :: msg
    type(elas_material) :: me   ! (for the contract's shared messages)
    select case (status)
    case (HM_ERR_INITIAL_STRESS)
      msg = 'initial stress not finite: normal stresses (11, 22, 33) = ('//num(-info(1))//', '// &
            num(-info(2))//', '//num(-info(3))//') (tension positive)'
    case (HM_ERR_NO_CONVERGENCE)
      msg = 'the elastic update overflowed (E times the strain increment is not a finite '// &
            'number): increment refused, stress and state unchanged'
    case (HM_ERR_STATE)
      msg = state_message(info, 'INIT', 'INIT, MODEL, NDIR = 0')
    case default
      msg = me%shared_message(status, info, props)
    end select
  end function elas_message

  !> The range that works for PROPS(i).
  function elas_prop_range(i, props) result(txt)
    integer, intent(in) :: i           !! PROPS index
    real(wp), intent(in) :: props(:)   !! PROPS of the call
    character(len=RANGE_LEN) :: txt
    select case (i)
    case (EP_E)
      txt = 'must be finite and > 0'
    case (EP_NU)
      txt = 'must be in (-1, 0.5)'
    case (EP_P0)
      txt = 'must be finite and >= 0'
    case default
      txt = 'must be finite'
    end select
    if (size(props) < 0) txt = ''   ! (no bound depends on another entry)
  end function elas_prop_range

end module elas_model
