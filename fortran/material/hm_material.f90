!> The one material entry every boundary calls (UMAT, C interface, f2py, UDSM): the registry
!> of models and the dispatch on the model id in PROPS(1). Each model lives in its own folder
!> (models/NAME) behind the contract of hm_contract; adding one is one line in model_for.
!> Internal convention: compression positive, 3D Voigt (11, 22, 33, 12, 13, 23), engineering
!> shear. The sign change to the FE convention happens in abi/hm_umat only.
module hm_material
  use hm_kinds, only: wp, finite
  use hm_status, only: HM_OK, HM_ERR_NPROPS, HM_ERR_BAD_MODEL, HM_ERR_NSTATV, HM_ERR_STATE
  use hm_text, only: num
  use hm_checks, only: HM_MSG_LEN, TITLE_LEN, PROP_NAME_LEN, PROP_UNIT_LEN, PROP_DESC_LEN, &
                       STATE_NAME_LEN, STATE_UNIT_LEN, STATE_DESC_LEN, common_message, &
                       state_header_ok
  use hm_contract, only: material_model, model_info
  use elas_model, only: elas_material
  use hmod_model, only: hmod_material
  use mdir_model, only: mdir_material
  implicit none
  private

  !> Largest model id (the registry's ids are 0 .. MODEL_ID_MAX, not all in use).
  integer, parameter, public :: MODEL_ID_MAX = 9

  public :: HM_MSG_LEN
  public :: material_update, material_update_batch, material_nstatv, material_message, material_layout
  public :: material_info, material_prop_info, material_state_info, model_id_of
  public :: material_state_check

contains

  !> The registry: the model with id `id`, left unallocated for an id not in use.
  pure subroutine model_for(id, m)
    integer, intent(in) :: id                             !! model id (PROPS(1))
    class(material_model), allocatable, intent(inout) :: m  !! the model (unallocated on entry)
    select case (id)
    case (0); allocate (elas_material :: m)      ! models/elastic: isotropic linear elasticity
    case (1); allocate (hmod_material :: m)     ! models/hmodel: H-microdirectional (2D)
    case (2); allocate (mdir_material :: m)     ! models/microdir: microdirectional (3D)
    case default
      ! no model with this id: m stays unallocated
    end select
  end subroutine model_for

  !> Model id in PROPS(1): a whole number that names a model of the registry, else -1 with
  !> HM_ERR_BAD_MODEL (HM_ERR_NPROPS when PROPS is empty).
  pure subroutine model_id_of(props, id, status)
    real(wp), intent(in) :: props(:)   !! PROPS as given by the host
    integer, intent(out) :: id         !! model id (-1 if unknown)
    integer, intent(out) :: status     !! HM_OK, HM_ERR_NPROPS or HM_ERR_BAD_MODEL
    class(material_model), allocatable :: m
    call model_of(props, id, status, m)
  end subroutine model_id_of

  !> model_id_of, and the model itself (allocated once: the registry's one allocation of a
  !> call; unallocated unless status is HM_OK).
  pure subroutine model_of(props, id, status, m)
    real(wp), intent(in) :: props(:)   !! PROPS as given by the host
    integer, intent(out) :: id         !! model id (-1 if unknown)
    integer, intent(out) :: status     !! HM_OK, HM_ERR_NPROPS or HM_ERR_BAD_MODEL
    class(material_model), allocatable, intent(inout) :: m  !! the model (unallocated on entry)
    id = -1
    if (size(props) < 1) then
      status = HM_ERR_NPROPS
      return
    end if
    status = HM_ERR_BAD_MODEL
    if (.not. (props(1) >= 0.0_wp .and. props(1) <= real(MODEL_ID_MAX, wp))) return
    if (props(1) /= aint(props(1))) return
    call model_for(nint(props(1)), m)
    if (.not. allocated(m)) return
    id = nint(props(1))
    status = HM_OK
  end subroutine model_of

  !> Id, title and sizes of model `id` (id = -1 in the result when there is no such model).
  pure function material_info(id) result(mi)
    integer, intent(in) :: id   !! model id
    type(model_info) :: mi
    class(material_model), allocatable :: m
    call model_for(id, m)
    if (allocated(m)) mi = m%info()
  end function material_info

  !> Name, unit and meaning of PROPS(i) of model `id` ('' when out of range).
  pure subroutine material_prop_info(id, i, name, unit, desc)
    integer, intent(in) :: id, i                          !! model id, PROPS index
    character(len=PROP_NAME_LEN), intent(out) :: name     !! name
    character(len=PROP_UNIT_LEN), intent(out) :: unit     !! unit
    character(len=PROP_DESC_LEN), intent(out) :: desc     !! meaning and range
    class(material_model), allocatable :: m
    name = ''
    unit = ''
    desc = ''
    call model_for(id, m)
    if (allocated(m)) call m%prop_info(i, name, unit, desc)
  end subroutine material_prop_info

  !> Name, unit and meaning of STATEV(i) of model `id` for a layout (ndir, ncoh).
  pure subroutine material_state_info(id, i, ndir, ncoh, name, unit, desc)
    integer, intent(in) :: id, i, ndir, ncoh               !! model id, index, layout
    character(len=STATE_NAME_LEN), intent(out) :: name     !! name
    character(len=STATE_UNIT_LEN), intent(out) :: unit     !! unit
    character(len=STATE_DESC_LEN), intent(out) :: desc     !! meaning
    class(material_model), allocatable :: m
    name = ''
    unit = ''
    desc = ''
    call model_for(id, m)
    if (allocated(m)) call m%state_info(i, ndir, ncoh, name, unit, desc)
  end subroutine material_state_info

  !> Validate PROPS; the STATEV layout they imply.
  pure subroutine material_layout(props, nstatv, ndir, ncoh, status, info)
    real(wp), intent(in) :: props(:)   !! PROPS
    integer, intent(out) :: nstatv     !! state variables needed (0 if invalid)
    integer, intent(out) :: ndir       !! directions (0: none)
    integer, intent(out) :: ncoh       !! cohorts per direction (1 but for renewal)
    integer, intent(out) :: status     !! HM_OK or a configuration error
    real(wp), intent(out) :: info(4)   !! details for the message
    class(material_model), allocatable :: m
    integer :: id
    nstatv = 0
    ndir = 0
    ncoh = 1
    call bad_model(props, id, status, info, m)
    if (status /= HM_OK) return
    call m%check_props(props, nstatv, ndir, ncoh, status, info)
  end subroutine material_layout

  !> Whether STATEV holds an initialised state of the model of PROPS with `ndir` directions and
  !> all its entries (for views of a state, e.g. the fabric): HM_OK, a PROPS error,
  !> HM_ERR_NSTATV (another NDIR or too few entries) or HM_ERR_STATE (not initialised, or of
  !> another model).
  pure subroutine material_state_check(props, statev, ndir, status)
    real(wp), intent(in) :: props(:)    !! PROPS
    real(wp), intent(in) :: statev(:)   !! STATEV
    integer, intent(in) :: ndir         !! directions the caller expects
    integer, intent(out) :: status      !! HM_OK or an HM_ERR_* code
    real(wp) :: info(4)
    integer :: nstatv, nd, ncoh
    call material_layout(props, nstatv, nd, ncoh, status, info)
    if (status /= HM_OK) return
    if (nd /= ndir .or. size(statev) < nstatv) then
      status = HM_ERR_NSTATV
    else if (.not. state_header_ok(statev, nint(props(1)), ndir)) then
      status = HM_ERR_STATE
    end if
  end subroutine material_state_check

  !> State variables needed by the model and parameters in PROPS (0 with status if invalid).
  pure subroutine material_nstatv(props, nstatv, status, info)
    real(wp), intent(in) :: props(:)   !! PROPS
    integer, intent(out) :: nstatv     !! state variables needed
    integer, intent(out) :: status     !! HM_OK or a configuration error
    real(wp), intent(out) :: info(4)   !! details for the message
    integer :: ndir, ncoh
    call material_layout(props, nstatv, ndir, ncoh, status, info)
  end subroutine material_nstatv

  !> One material update, dispatched on the model id in PROPS(1) (hm_contract: update). On
  !> any failure `sig` and `statev` are left as they were and `ddsdde` is zero.
  pure subroutine material_update(props, statev, sig, deps, ddsdde, nsub, status, info, sig_start)
    real(wp), intent(in) :: props(:)         !! PROPS (see the model's props module)
    real(wp), intent(inout) :: statev(:)     !! STATEV (see the model's state module)
    real(wp), intent(inout) :: sig(6)        !! stress, compression positive
    real(wp), intent(in) :: deps(6)          !! strain increment, compression positive
    real(wp), intent(out) :: ddsdde(6, 6)    !! consistent tangent d sig / d deps
    integer, intent(out) :: nsub             !! sub-increments used
    integer, intent(out) :: status           !! HM_OK or an HM_ERR_* code
    real(wp), intent(out) :: info(4)         !! details for the message
    real(wp), intent(out), optional :: sig_start(6)  !! stress at the start of the increment
                                             !! (the initial state on the first call)
    class(material_model), allocatable :: m
    real(wp) :: s0(6)
    integer :: id
    ddsdde = 0.0_wp
    nsub = 0
    s0 = sig
    call bad_model(props, id, status, info, m)
    if (status == HM_OK) call m%update(props, statev, sig, deps, ddsdde, nsub, status, info, s0)
    if (present(sig_start)) sig_start = s0
  end subroutine material_update

  !> npt material updates with the same PROPS (one point a column), each exactly as
  !> material_update would make it: the model is found once, then its update_batch (hm_contract)
  !> takes the points. A refused point keeps its `sig` and `statev` (status(i), info(:, i)),
  !> and the others go on.
  pure subroutine material_update_batch(props, statev, sig, deps, ddsdde, nsub, status, info, &
                                        sig_start)
    real(wp), intent(in) :: props(:)                       !! PROPS, shared by all points
    real(wp), intent(inout), contiguous :: statev(:, :)    !! STATEV (NSTATV, npt)
    real(wp), intent(inout), contiguous :: sig(:, :)       !! stress (6, npt), compression +
    real(wp), intent(in), contiguous :: deps(:, :)         !! strain increment (6, npt)
    real(wp), intent(out), contiguous :: ddsdde(:, :, :)   !! tangent (6, 6, npt)
    integer, intent(out) :: nsub(:)                        !! sub-increments used, per point
    integer, intent(out) :: status(:)                      !! HM_OK or an HM_ERR_* code, per point
    real(wp), intent(out), contiguous :: info(:, :)        !! details (4, npt)
    real(wp), intent(out), contiguous :: sig_start(:, :)   !! stress at the start (6, npt)
    class(material_model), allocatable :: m
    real(wp) :: inf(4)
    integer :: id, st, i
    call bad_model(props, id, st, inf, m)
    if (st /= HM_OK) then
      ddsdde = 0.0_wp
      nsub = 0
      sig_start = sig
      do i = 1, size(status)
        status(i) = st
        info(:, i) = inf
      end do
      return
    end if
    call m%update_batch(props, statev, sig, deps, ddsdde, nsub, status, info, sig_start)
  end subroutine material_update_batch

  !> The model of PROPS and its id, or a refusal with its details.
  pure subroutine bad_model(props, id, status, info, m)
    real(wp), intent(in) :: props(:)   !! PROPS
    integer, intent(out) :: id         !! model id (-1 if unknown)
    integer, intent(out) :: status     !! HM_OK, HM_ERR_NPROPS or HM_ERR_BAD_MODEL
    real(wp), intent(out) :: info(4)   !! details for the message
    class(material_model), allocatable, intent(inout) :: m  !! the model (if HM_OK)
    call model_of(props, id, status, m)
    info = 0.0_wp
    if (status == HM_ERR_NPROPS) info(2) = 1.0_wp
    if (status == HM_ERR_BAD_MODEL) info(1) = props(1)
  end subroutine bad_model

  !> A message a user can act on, for a status code and its info values: the model's own, or
  !> the registry's for an unknown model.
  function material_message(status, info, props) result(msg)
    integer, intent(in) :: status      !! HM_* code
    real(wp), intent(in) :: info(4)    !! details returned with it
    real(wp), intent(in) :: props(:)   !! PROPS of the call (for names and ranges)
    character(len=HM_MSG_LEN) :: msg
    class(material_model), allocatable :: m
    integer :: id, mstat
    call model_id_of(props, id, mstat)
    if (status == HM_ERR_BAD_MODEL .or. (status == HM_ERR_NPROPS .and. size(props) < 1)) then
      msg = unknown_model_message(info)
    else if (mstat == HM_OK) then
      call model_for(id, m)
      msg = m%message(status, info, props)
    else
      msg = common_message(status, info)
    end if
  end function material_message

  !> PROPS(1) names no model: the models there are.
  function unknown_model_message(info) result(msg)
    real(wp), intent(in) :: info(4)    !! (PROPS(1), ...)
    character(len=HM_MSG_LEN) :: msg
    character(len=:), allocatable :: list
    type(model_info) :: mi
    integer :: id
    list = ''
    do id = 0, MODEL_ID_MAX
      mi = material_info(id)
      if (mi%id < 0) cycle
      if (len(list) > 0) list = list//', '
      list = list//num(real(id, wp))//' = '//trim(mi%title)
    end do
    if (info(2) == 1.0_wp) then
      msg = 'no material constants (NPROPS = 0): PROPS(1) must name the model; available: '//list
    else
      msg = 'unknown model id PROPS(1) = '//num(info(1), 6)//'; available: '//list
    end if
  end function unknown_model_message

end module hm_material
