!> The contract every model exports (models/NAME/NAME_model.f90), and that the registry
!> (hm_material) and the boundaries (abi/) rely on. A model is a type extending
!> `material_model`; it holds no data (re-entrant: every procedure works on its arguments), so
!> its procedures are `nopass`. Internal convention: compression positive, 3D Voigt
!> (11, 22, 33, 12, 13, 23), engineering shear strains.
!>
!> Adding a model: a folder models/NAME with its PROPS and STATEV layouts, its physics and a
!> NAME_model.f90 defining the type and these procedures; one line in hm_material's registry.
module hm_contract
  use hm_kinds, only: wp
  use hm_status, only: HM_ERR_NPROPS, HM_ERR_BAD_PARAMETER, HM_ERR_NSTATV, HM_ERR_NTENS
  use hm_text, only: num
  use hm_checks, only: HM_MSG_LEN, TITLE_LEN, PROP_NAME_LEN, PROP_UNIT_LEN, PROP_DESC_LEN, &
                       STATE_NAME_LEN, STATE_UNIT_LEN, STATE_DESC_LEN, RANGE_LEN, common_message, &
                       bad_parameter_message, prop_entry
  implicit none
  private

  !> What a host needs to know of a model before calling it.
  type, public :: model_info
    integer :: id = -1                       !! model id (PROPS(1))
    character(len=TITLE_LEN) :: name = ''    !! e.g. 'H-microdirectional'
    character(len=TITLE_LEN) :: title = ''   !! e.g. 'H-microdirectional (2D, plane strain)'
    integer :: nprops_min = 0                !! PROPS entries it needs
    integer :: nprops_max = 0                !! PROPS entries it reads (optional ones included)
    integer :: nprops_host = 0               !! entries of a fixed parameter table (PLAXIS UDSM)
    integer :: nheader = 0                   !! named STATEV entries before any per-direction block
    character(len=TITLE_LEN) :: nstatv_rule = ''  !! NSTATV as a formula, e.g. '7 + 5*NDIR'
    integer :: dims = 3                      !! 2: plane strain (11, 22, 12), 3: 3D
    !> STATEV entry that is > 0 when the last response was not elastic (a fraction of sliding
    !> contacts: PLAXIS' IPL), 0 if the model has none
    integer :: islide = 0
  end type model_info

  type, abstract, public :: material_model
  contains
    procedure(info_i), deferred, nopass :: info
    procedure(prop_info_i), deferred, nopass :: prop_info
    procedure(check_props_i), deferred, nopass :: check_props
    procedure(state_info_i), deferred, nopass :: state_info
    procedure(update_i), deferred, nopass :: update
    procedure(message_i), deferred, nopass :: message
    procedure(prop_range_i), deferred, nopass :: prop_range
    procedure :: shared_message => contract_message
    procedure :: prop_name => contract_prop_name
    procedure :: state_name => contract_state_name
    !> Many points with the same PROPS (update_batch_i below); the default updates them one after
    !> the other with `update`. A model may override it to share what does not change between
    !> the points (PROPS validated once, direction sets, work arrays), each point's result
    !> bit-identical to its own `update`.
    procedure :: update_batch => contract_update_batch
  end type material_model

  abstract interface
    !> Id, title and sizes of the model.
    pure function info_i() result(mi)
      import :: model_info
      implicit none
      type(model_info) :: mi
    end function info_i

    !> Name, unit and meaning of PROPS(i) ('' out of range).
    pure subroutine prop_info_i(i, name, unit, desc)
      import :: PROP_NAME_LEN, PROP_UNIT_LEN, PROP_DESC_LEN
      implicit none
      integer, intent(in) :: i                              !! PROPS index
      character(len=PROP_NAME_LEN), intent(out) :: name     !! name
      character(len=PROP_UNIT_LEN), intent(out) :: unit     !! unit
      character(len=PROP_DESC_LEN), intent(out) :: desc     !! meaning and range
    end subroutine prop_info_i

    !> Validate PROPS; the STATEV layout they imply (NSTATV, directions, cohorts).
    pure subroutine check_props_i(props, nstatv, ndir, ncoh, status, info)
      import :: wp
      implicit none
      real(wp), intent(in) :: props(:)   !! PROPS
      integer, intent(out) :: nstatv     !! state variables needed (0 if invalid)
      integer, intent(out) :: ndir       !! directions of the state (0: none)
      integer, intent(out) :: ncoh       !! entries per direction and block (1 but for renewal)
      integer, intent(out) :: status     !! HM_OK or a configuration error
      real(wp), intent(out) :: info(4)   !! details for the message
    end subroutine check_props_i

    !> Name, unit and meaning of STATEV(i) of a state with ndir directions, ncoh cohorts.
    pure subroutine state_info_i(i, ndir, ncoh, name, unit, desc)
      import :: STATE_NAME_LEN, STATE_UNIT_LEN, STATE_DESC_LEN
      implicit none
      integer, intent(in) :: i, ndir, ncoh                   !! index, layout (check_props)
      character(len=STATE_NAME_LEN), intent(out) :: name     !! name
      character(len=STATE_UNIT_LEN), intent(out) :: unit     !! unit
      character(len=STATE_DESC_LEN), intent(out) :: desc     !! meaning
    end subroutine state_info_i

    !> One update. On the first call (STATEV(INIT) = 0) the state is built from `sig` (if not
    !> zero) or from the model's initial pressure, then the increment is applied. On failure
    !> `sig` and `statev` are left as they came in and `ddsdde` is zero.
    pure subroutine update_i(props, statev, sig, deps, ddsdde, nsub, status, info, sig_start)
      import :: wp
      implicit none
      real(wp), intent(in) :: props(:)         !! PROPS
      real(wp), intent(inout) :: statev(:)     !! STATEV
      real(wp), intent(inout) :: sig(6)        !! stress, compression positive
      real(wp), intent(in) :: deps(6)          !! strain increment, compression positive
      real(wp), intent(out) :: ddsdde(6, 6)    !! consistent tangent d sig / d deps
      integer, intent(out) :: nsub             !! sub-increments used
      integer, intent(out) :: status           !! HM_OK or an HM_ERR_* code
      real(wp), intent(out) :: info(4)         !! details for the message
      real(wp), intent(out) :: sig_start(6)    !! stress at the start (the initial state first)
    end subroutine update_i

    !> A message a user can act on, for a status code of this model and its details.
    function message_i(status, info, props) result(msg)
      import :: wp, HM_MSG_LEN
      implicit none
      integer, intent(in) :: status      !! HM_* code
      real(wp), intent(in) :: info(4)    !! details returned with it
      real(wp), intent(in) :: props(:)   !! PROPS of the call
      character(len=HM_MSG_LEN) :: msg
    end function message_i

    !> The range of values that works for PROPS(i), for the message of a refusal.
    function prop_range_i(i, props) result(txt)
      import :: wp, RANGE_LEN
      implicit none
      integer, intent(in) :: i           !! PROPS index
      real(wp), intent(in) :: props(:)   !! PROPS of the call (a bound may depend on another)
      character(len=RANGE_LEN) :: txt
    end function prop_range_i
  end interface

contains

  !> The messages every model words the same way, from its contract (title, PROPS names and
  !> ranges, dimension): too few PROPS or STATEV, a PROPS entry out of range, a stress layout
  !> the model cannot take; the model-independent ones (hm_checks) otherwise. A model's own
  !> message function falls back on it.
  function contract_message(self, status, info, props) result(msg)
    class(material_model), intent(in) :: self   !! the model
    integer, intent(in) :: status      !! HM_* code
    real(wp), intent(in) :: info(4)    !! details returned with it
    real(wp), intent(in) :: props(:)   !! PROPS of the call
    character(len=HM_MSG_LEN) :: msg
    type(model_info) :: mi
    character(len=:), allocatable :: names
    integer :: i
    mi = self%info()
    select case (status)
    case (HM_ERR_NPROPS)
      names = trim(self%prop_name(1))
      do i = 2, nint(max(1.0_wp, min(real(mi%nprops_max, wp), info(2))))
        names = names//', '//trim(self%prop_name(i))
      end do
      msg = 'too few material constants: NPROPS = '//num(info(1))//', the '//trim(mi%name)// &
            ' model (MODEL = '//num(real(mi%id, wp))//') reads '//num(info(2))//' ('//names//')'
    case (HM_ERR_BAD_PARAMETER)
      i = prop_entry(info, props)
      msg = bad_parameter_message(info, self%prop_name(i), self%prop_range(i, props))
    case (HM_ERR_NSTATV)
      msg = 'too few state variables: NSTATV = '//num(info(1))//', the model needs '// &
            num(info(2))
      if (info(3) > 0.0_wp) msg = trim(msg)//' for NDIR = '//num(info(3))
      msg = trim(msg)//' ('//trim(mi%nstatv_rule)//'); set *DEPVAR to at least that'
    case (HM_ERR_NTENS)
      msg = 'unsupported stress components: NTENS = '//num(info(1))//', NDI = '//num(info(2))// &
            ', NSHR = '//num(info(3))//'; '
      if (mi%dims == 2) then
        msg = trim(msg)//' the 2D model needs plane strain (NTENS = 4) or 3D-expanded plane '// &
              'strain (NTENS = 6 with zero out-of-plane strain); plane stress is not supported'
      else
        msg = trim(msg)//' the 3D model needs NTENS = 6 (3D) or NTENS = 4 (plane strain, '// &
              'axisymmetric: 13 and 23 are zero by symmetry); plane stress is not supported'
      end if
    case default
      msg = common_message(status, info)
    end select
  end function contract_message

  !> npt points (one a column) with the same PROPS, each updated exactly as `update` would
  !> update it alone (bit for bit, refusals included: a refused point keeps its `sig` and
  !> `statev`, status(i) and info(:, i) say why, and the other points go on). The contract's
  !> default: `update`, point after point. A model's override keeps these dummies and their
  !> attributes (and the pass argument, as its procedures are otherwise nopass).
  pure subroutine contract_update_batch(self, props, statev, sig, deps, ddsdde, nsub, status, &
                                        info, sig_start)
    class(material_model), intent(in) :: self              !! the model
    real(wp), intent(in) :: props(:)                       !! PROPS, shared by all points
    real(wp), intent(inout), contiguous :: statev(:, :)    !! STATEV (NSTATV, npt)
    real(wp), intent(inout), contiguous :: sig(:, :)       !! stress (6, npt), compression +
    real(wp), intent(in), contiguous :: deps(:, :)         !! strain increment (6, npt)
    real(wp), intent(out), contiguous :: ddsdde(:, :, :)   !! tangent (6, 6, npt)
    integer, intent(out) :: nsub(:)                        !! sub-increments used, per point
    integer, intent(out) :: status(:)                      !! HM_OK or an HM_ERR_* code, per point
    real(wp), intent(out), contiguous :: info(:, :)        !! details (4, npt)
    real(wp), intent(out), contiguous :: sig_start(:, :)   !! stress at the start (6, npt)
    integer :: i
    do i = 1, size(statev, 2)
      call self%update(props, statev(:, i), sig(:, i), deps(:, i), ddsdde(:, :, i), nsub(i), &
                       status(i), info(:, i), sig_start(:, i))
    end do
  end subroutine contract_update_batch

  !> Name of PROPS(i) of the model ('' out of range).
  pure function contract_prop_name(self, i) result(name)
    class(material_model), intent(in) :: self   !! the model
    integer, intent(in) :: i                    !! PROPS index
    character(len=PROP_NAME_LEN) :: name
    character(len=PROP_UNIT_LEN) :: unit
    character(len=PROP_DESC_LEN) :: desc
    call self%prop_info(i, name, unit, desc)
  end function contract_prop_name

  !> Name of STATEV(i) in the layout that PROPS imply ('' out of range).
  pure function contract_state_name(self, i, props) result(name)
    class(material_model), intent(in) :: self   !! the model
    integer, intent(in) :: i                    !! STATEV index
    real(wp), intent(in) :: props(:)            !! PROPS of the call
    character(len=STATE_NAME_LEN) :: name
    character(len=STATE_UNIT_LEN) :: unit
    character(len=STATE_DESC_LEN) :: desc
    real(wp) :: info(4)
    integer :: nstatv, ndir, ncoh, status
    call self%check_props(props, nstatv, ndir, ncoh, status, info)
    name = ''
    if (nstatv > 0) call self%state_info(i, ndir, ncoh, name, unit, desc)
  end function contract_state_name

end module hm_contract
