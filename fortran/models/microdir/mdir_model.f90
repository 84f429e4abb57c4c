!> The microdirectional model (MODEL = 2, paper section 2) behind the model contract
!> (material/hm_contract): PROPS validation, the first call's initial state, the checks of a
!> later call's state, the update (mdir_physics) and the model's messages.
!> Internal convention: compression positive, 3D Voigt (11, 22, 33, 12, 13, 23), engineering
!> shear.
module mdir_model
  use hm_kinds, only: wp, finite
  use hm_status, only: HM_OK, HM_ERR_NO_CONVERGENCE, HM_ERR_INADMISSIBLE_INITIAL, &
                       HM_ERR_INITIAL_STRESS, HM_ERR_STATE
  use hm_text, only: num
  use hm_tensor, only: strain_emax
  use hm_checks, only: HM_MSG_LEN, PROP_NAME_LEN, PROP_UNIT_LEN, PROP_DESC_LEN, STATE_NAME_LEN, &
                       STATE_UNIT_LEN, STATE_DESC_LEN, check_call, params_info, prop, &
                       state_message, state_entry
  use hm_contract, only: material_model, model_info
  use mdir_props, only: MDIR_ID, mdir_params, mdir_params_from_props, mdir_prop_info, &
                        mdir_prop_range, MDIR_NPROPS, MDP_NDIR
  use mdir_state, only: mdir_nstatv, mdir_state_info, mdir_state_ok, MDIR_NHEADER, MDS_FRAC_SLIDE
  use mdir_physics, only: microdir_init, microdir_update, microdir_substeps, MDIR_WORK_COLS
  implicit none
  private

  !> The invariants mdir_state_ok checks, for the message of a corrupt state.
  character(len=*), parameter :: INVARIANTS = 'forces and strains finite, |g_t| <= tan(PHI_G) '// &
       'g_n, OMEGA >= 0, a unit cone axis when HAS_CONE = 1, fractions in [0, 1]'

  !> The microdirectional model (hm_contract).
  type, extends(material_model), public :: mdir_material
  contains
    procedure, nopass :: info => mdir_info
    procedure, nopass :: prop_info => mdir_prop_info
    procedure, nopass :: check_props => mdir_check_props
    procedure, nopass :: state_info => state_info_3
    procedure, nopass :: update => mdir_update
    procedure, nopass :: message => mdir_message
    procedure, nopass :: prop_range => mdir_prop_range
    procedure :: update_batch => mdir_update_batch
  end type mdir_material

contains

  !> Id, title and sizes (hm_contract).
  pure function mdir_info() result(mi)
    type(model_info) :: mi
    mi = model_info(id=MDIR_ID, name='microdirectional', title='microdirectional (3D)', &
                    nprops_min=MDIR_NPROPS, &
                    nprops_max=MDIR_NPROPS, nprops_host=MDIR_NPROPS, nheader=MDIR_NHEADER, &
                    dims=3, islide=MDS_FRAC_SLIDE, nstatv_rule='18 + 4*NDIR')
  end function mdir_info

  !> STATEV names with the contract's arguments (no cohorts in this model).
  pure subroutine state_info_3(i, ndir, ncoh, name, unit, desc)
    integer, intent(in) :: i, ndir, ncoh                   !! index, layout
    character(len=STATE_NAME_LEN), intent(out) :: name     !! name
    character(len=STATE_UNIT_LEN), intent(out) :: unit     !! unit
    character(len=STATE_DESC_LEN), intent(out) :: desc     !! meaning
    if (ncoh < 0) return   ! (ncoh is 1: a state without cohorts)
    call mdir_state_info(i, ndir, name, unit, desc)
  end subroutine state_info_3

  !> PROPS of this model: their STATEV layout (hm_contract).
  pure subroutine mdir_check_props(props, nstatv, ndir, ncoh, status, info)
    real(wp), intent(in) :: props(:)   !! PROPS
    integer, intent(out) :: nstatv     !! state variables needed (0 if invalid)
    integer, intent(out) :: ndir       !! directions
    integer, intent(out) :: ncoh       !! 1 (no cohorts)
    integer, intent(out) :: status     !! HM_OK or a configuration error
    real(wp), intent(out) :: info(4)   !! details for the message
    type(mdir_params) :: par
    call checked_params(props, par, status, info)
    ndir = par%ndir
    ncoh = 1
    nstatv = merge(mdir_nstatv(par%ndir), 0, status == HM_OK)
  end subroutine mdir_check_props

  !> PROPS validated, with the details of a refusal.
  pure subroutine checked_params(props, par, status, info)
    real(wp), intent(in) :: props(:)         !! PROPS
    type(mdir_params), intent(out) :: par    !! validated parameters
    integer, intent(out) :: status           !! HM_OK or a configuration error
    real(wp), intent(out) :: info(4)         !! details for the message
    integer :: bad
    call mdir_params_from_props(props, par, status, bad)
    info = params_info(props, status, bad, MDIR_NPROPS)
  end subroutine checked_params

  !> One update of the microdirectional model (MODEL = 2), 3D: all six components are used
  !> (hm_contract).
  pure subroutine mdir_update(props, statev, sig, deps, ddsdde, nsub, status, info, sig_start)
    real(wp), intent(in) :: props(:)         !! PROPS (see mdir_props)
    real(wp), intent(inout) :: statev(:)     !! STATEV (see mdir_state)
    real(wp), intent(inout) :: sig(6)        !! stress, compression positive
    real(wp), intent(in) :: deps(6)          !! strain increment, compression positive
    real(wp), intent(out) :: ddsdde(6, 6)    !! consistent tangent d sig / d deps
    integer, intent(out) :: nsub             !! sub-increments used
    integer, intent(out) :: status           !! HM_OK or an HM_ERR_* code
    real(wp), intent(out) :: info(4)         !! details for the message
    real(wp), intent(out) :: sig_start(6)    !! stress at the start of the increment
    type(mdir_params) :: par

    sig_start = sig
    ddsdde = 0.0_wp
    nsub = 0
    call checked_params(props, par, status, info)
    if (status /= HM_OK) return
    call mdir_update_par(par, statev, sig, deps, ddsdde, nsub, status, info, sig_start)
  end subroutine mdir_update

  !> Many points with the same PROPS (hm_contract: update_batch): PROPS validated once, the work
  !> arrays of the update (the state copy, the per-direction arrays) allocated once, and their
  !> part that depends on PROPS and the directions only (the rule, its Voigt rows, the cone's
  !> ramp limits: mdir_physics:md_setup) made by the first point that reaches the update and
  !> kept for the others; every point then as mdir_update makes it, bit for bit (the same code
  !> makes those columns in a single call).
  pure subroutine mdir_update_batch(self, props, statev, sig, deps, ddsdde, nsub, status, info, &
                                    sig_start)
    class(mdir_material), intent(in) :: self               !! the model
    real(wp), intent(in) :: props(:)                       !! PROPS, shared by all points
    real(wp), intent(inout), contiguous :: statev(:, :)    !! STATEV (NSTATV, npt)
    real(wp), intent(inout), contiguous :: sig(:, :)       !! stress (6, npt), compression +
    real(wp), intent(in), contiguous :: deps(:, :)         !! strain increment (6, npt)
    real(wp), intent(out), contiguous :: ddsdde(:, :, :)   !! tangent (6, 6, npt)
    integer, intent(out) :: nsub(:)                        !! sub-increments used, per point
    integer, intent(out) :: status(:)                      !! HM_OK or an HM_ERR_* code, per point
    real(wp), intent(out), contiguous :: info(:, :)        !! details (4, npt)
    real(wp), intent(out), contiguous :: sig_start(:, :)   !! stress at the start (6, npt)
    type(mdir_params) :: par
    real(wp), allocatable :: st(:), wa(:, :)
    integer, allocatable :: wia(:, :)
    real(wp) :: inf(4)
    integer :: i, stt, ierr
    logical :: ready

    sig_start = sig
    ddsdde = 0.0_wp
    nsub = 0
    call checked_params(props, par, stt, inf)
    do i = 1, size(status)
      status(i) = stt
      info(:, i) = inf
    end do
    if (stt /= HM_OK) return
    allocate (st(mdir_nstatv(par%ndir)), stat=ierr)
    if (ierr == 0) allocate (wa(par%ndir, MDIR_WORK_COLS), stat=ierr)
    if (ierr == 0) allocate (wia(par%ndir, 3), stat=ierr)
    ready = .false.
    do i = 1, size(status)
      if (ierr == 0) then
        call mdir_update_par(par, statev(:, i), sig(:, i), deps(:, i), ddsdde(:, :, i), nsub(i), &
                             status(i), info(:, i), sig_start(:, i), st, wa, wia, ready)
      else
        call mdir_update_par(par, statev(:, i), sig(:, i), deps(:, i), ddsdde(:, :, i), nsub(i), &
                             status(i), info(:, i), sig_start(:, i))
      end if
    end do
  end subroutine mdir_update_batch

  !> mdir_update on validated parameters; with the work arrays of a batch (st: the state copy,
  !> at least mdir_nstatv entries; wa, wia: microdir_update's), else allocated here.
  pure subroutine mdir_update_par(par, statev, sig, deps, ddsdde, nsub, status, info, sig_start, &
                                  st, wa, wia, ready)
    type(mdir_params), intent(in) :: par     !! validated parameters
    real(wp), intent(inout) :: statev(:)     !! STATEV (see mdir_state)
    real(wp), intent(inout) :: sig(6)        !! stress, compression positive
    real(wp), intent(in) :: deps(6)          !! strain increment, compression positive
    real(wp), intent(inout) :: ddsdde(6, 6)  !! consistent tangent d sig / d deps (zero on entry)
    integer, intent(inout) :: nsub           !! sub-increments used (zero on entry)
    integer, intent(out) :: status           !! HM_OK or an HM_ERR_* code
    real(wp), intent(inout) :: info(4)       !! details for the message
    real(wp), intent(inout) :: sig_start(6)  !! stress at the start of the increment (sig on entry)
    real(wp), intent(inout), optional, contiguous :: st(:)     !! work: the state copy
    real(wp), intent(inout), optional, contiguous :: wa(:, :)  !! work of microdir_update
    integer, intent(inout), optional, contiguous :: wia(:, :)  !! work of microdir_update
    logical, intent(inout), optional :: ready  !! wa holds md_setup's columns (microdir_update)
    real(wp), allocatable :: st0(:)
    real(wp) :: emax
    integer :: need, bad, ierr
    logical :: first

    need = mdir_nstatv(par%ndir)
    emax = 0.0_wp
    if (all(finite(deps))) emax = strain_emax(deps)
    call check_call(statev, need, MDIR_ID, par%ndir, deps, emax, par%de_max, first, &
                    status, info)
    if (status /= HM_OK) return
    if (.not. first) then
      bad = mdir_state_ok(statev, par%ndir, par%mu)
      if (bad /= 0) then
        status = HM_ERR_STATE
        info(1:3) = [3.0_wp, real(bad, wp), statev(bad)]
        return
      end if
    end if
    if (present(st)) then
      call mdir_update_on(par, need, first, statev, sig, deps, ddsdde, nsub, status, info, &
                          sig_start, st(1:need), wa, wia, ready)
      return
    end if
    ! The update works on a copy of the state it needs (not of the whole STATEV: a host may pass
    ! more), on the heap: this model's per-direction work arrays are large (mdir_physics).
    allocate (st0(need), stat=ierr)
    if (ierr /= 0) then
      status = HM_ERR_NO_CONVERGENCE
      info = [0.0_wp, 0.0_wp, 0.0_wp, 1.0_wp]
      return
    end if
    call mdir_update_on(par, need, first, statev, sig, deps, ddsdde, nsub, status, info, &
                        sig_start, st0, wa, wia)
  end subroutine mdir_update_par

  !> The update of a call that passed the checks, on the state copy st (need entries): the
  !> first call's initial state, the update, its finiteness check, then the commit.
  pure subroutine mdir_update_on(par, need, first, statev, sig, deps, ddsdde, nsub, status, info, &
                                 sig_start, st, wa, wia, ready)
    type(mdir_params), intent(in) :: par     !! validated parameters
    integer, intent(in) :: need              !! STATEV entries of the model
    logical, intent(in) :: first             !! the state is to be built
    real(wp), intent(inout) :: statev(:)     !! STATEV (see mdir_state)
    real(wp), intent(inout) :: sig(6)        !! stress, compression positive
    real(wp), intent(in) :: deps(6)          !! strain increment, compression positive
    real(wp), intent(inout) :: ddsdde(6, 6)  !! consistent tangent d sig / d deps (zero on entry)
    integer, intent(inout) :: nsub           !! sub-increments used (zero on entry)
    integer, intent(out) :: status           !! HM_OK or an HM_ERR_* code
    real(wp), intent(inout) :: info(4)       !! details for the message
    real(wp), intent(inout) :: sig_start(6)  !! stress at the start of the increment
    real(wp), intent(inout) :: st(need)      !! work: the state copy
    real(wp), intent(inout), optional, contiguous :: wa(:, :)  !! work of microdir_update
    integer, intent(inout), optional, contiguous :: wia(:, :)  !! work of microdir_update
    logical, intent(inout), optional :: ready  !! wa holds md_setup's columns (microdir_update)
    real(wp) :: sig0(6), sg(6), dd(6, 6)

    st = statev(1:need)
    if (first) then
      if (.not. all(finite(sig))) then
        status = HM_ERR_INITIAL_STRESS
        info(1:3) = sig(1:3)
        return
      end if
      sig0 = sig
      if (all(sig0 == 0.0_wp)) sig0 = [par%p0, par%p0, par%p0, 0.0_wp, 0.0_wp, 0.0_wp]
      call microdir_init(par, sig0, st, sg, status, info)
      if (status /= HM_OK) return
      sig_start = sg
    end if

    call microdir_update(par, deps, st, sg, dd, status, info, wa, wia, ready)
    if (status /= HM_OK) return
    if (.not. (all(finite(sg)) .and. all(finite(dd)) .and. mdir_state_ok(st, par%ndir, par%mu) == 0)) then
      status = HM_ERR_NO_CONVERGENCE
      info = 0.0_wp
      sig_start = sig
      return
    end if
    nsub = microdir_substeps(par, deps)
    sig = sg
    ddsdde = dd
    statev(1:need) = st
    status = HM_OK
  end subroutine mdir_update_on

  !> Messages of the microdirectional model (MODEL = 2) where they differ from the H-model's.
  function mdir_message(status, info, props) result(msg)
    integer, intent(in) :: status      !! HM_* code
    real(wp), intent(in) :: info(4)    !! details returned with it
    real(wp), intent(in) :: props(:)   !! PROPS of the call
    character(len=HM_MSG_LEN) :: msg
    type(mdir_material) :: me   ! (for the contract's names of PROPS and STATEV entries)
    select case (status)
    case (HM_ERR_NO_CONVERGENCE)
      if (info(4) == 1.0_wp) then
        msg = 'could not allocate the work arrays of the microdirectional update: increment '// &
              'refused, stress and state unchanged'
      else
        msg = 'the microdirectional update gave a non-finite stress, tangent or state: '// &
              'increment refused, stress and state unchanged; cut the time step back'
      end if
    case (HM_ERR_INADMISSIBLE_INITIAL)
      msg = 'initial stress not admissible: direction '//num(info(1))//' would need a '// &
            'tensile normal force (scaled gn = '//num(info(2), 5)//' at mean pressure '// &
            num(info(3), 5)//'). With normal initial forces gn = n.B.n, B = 3 p I + 7.5 '// &
            'dev(sigma), the smallest principal stress must be at least 0.6 times the mean '// &
            'pressure'
    case (HM_ERR_INITIAL_STRESS)
      msg = 'initial stress not compressive: normal stresses (11, 22, 33) = ('// &
            num(-info(1))//', '//num(-info(2))//', '//num(-info(3))//') (tension positive) '// &
            'have no compressive mean; give a compressive STRESS on the first call (*INITIAL '// &
            'CONDITIONS, TYPE=STRESS) or P0 > 0'
    case (HM_ERR_STATE)
      msg = state_message(info, me%state_name(state_entry(info), props), INVARIANTS)
    case default
      msg = me%shared_message(status, info, props)
    end select
  end function mdir_message

end module mdir_model
