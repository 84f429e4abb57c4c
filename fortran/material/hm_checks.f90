!> What every model shares (material/): the common STATEV header, the first checks of PROPS
!> and of a call, the sub-increment bounds, and the model-independent messages. A model's own
!> folder (models/NAME) holds its PROPS and STATEV layouts, its physics and its messages; the
!> registry (hm_material) dispatches on the model id.
!>
!> Common STATEV header of every model:
!>
!> | index | name  | meaning                                             |
!> |-------|-------|-----------------------------------------------------|
!> | 1     | INIT  | 0 before the first call, 1 once initialised         |
!> | 2     | MODEL | model id the state was made for                     |
!> | 3     | NDIR  | direction count the state was made for (0: none)    |
module hm_checks
  use hm_kinds, only: wp, finite
  use hm_status, only: HM_OK, HM_ERR_NPROPS, HM_ERR_BAD_MODEL, HM_ERR_BAD_PARAMETER, HM_ERR_NSTATV, &
                       HM_ERR_NONFINITE_STRAIN, HM_ERR_INCREMENT_TOO_LARGE, HM_ERR_STATE
  use hm_substep, only: MAX_SUB, SUB_SLACK
  use hm_text, only: num
  implicit none
  private

  integer, parameter, public :: S_INIT = 1, S_MODEL = 2, S_NDIR = 3  !! common STATEV header
  integer, parameter, public :: HM_MSG_LEN = 480     !! length of a kernel message
  integer, parameter, public :: RANGE_LEN = 160      !! length of a "range that works" text
  integer, parameter, public :: PROP_NAME_LEN = 12, PROP_UNIT_LEN = 16, PROP_DESC_LEN = 80
  !> (the same lengths as PROPS': one table routine, table_row, serves both)
  integer, parameter, public :: STATE_NAME_LEN = PROP_NAME_LEN, STATE_UNIT_LEN = PROP_UNIT_LEN, &
                                STATE_DESC_LEN = PROP_DESC_LEN
  integer, parameter, public :: TITLE_LEN = 60       !! length of a model's title

  real(wp), parameter, public :: DE_SUB_MIN = 1.0e-7_wp      !! smallest DE_SUB accepted (not 0)
  real(wp), parameter, public :: DE_MAX_DEFAULT = 5.0e-2_wp  !! default largest accepted increment
  !> DE_MAX accepted (when not 0): smaller would make every host increment a cutback, larger
  !> is not a small-strain increment
  real(wp), parameter, public :: DE_MAX_MIN = 1.0e-6_wp, DE_MAX_MAX = 1.0_wp
  real(wp), parameter, public :: LAMBDA_MAX = 1000.0_wp  !! largest fabric or renewal rate accepted
  !> Tolerance on a stored unit quantity (cos^2 + sin^2 = 1, a unit axis): the updates
  !> renormalise to round-off every call, so anything larger is a corrupt state.
  real(wp), parameter, public :: UNIT_TOL = 1.0e-8_wp

  public :: check_model_props, de_max_ok, de_sub_min_for, substeps_ok, layout_name
  public :: state_header_ok, check_call, params_info, prop, common_message, de_sub_range
  public :: de_max_range, bad_parameter_message, state_message, state_entry, prop_entry
  public :: table_row, first_nonfinite

contains

  !> The start of every PROPS validation: PROPS(1) names `model`, there are at least `n`
  !> entries and the first `n` are finite. On failure `status` is set, `bad` the index.
  pure subroutine check_model_props(props, model, n, status, bad)
    real(wp), intent(in) :: props(:)   !! PROPS as given by the host
    integer, intent(in) :: model       !! model id expected in PROPS(1)
    integer, intent(in) :: n           !! PROPS entries the model reads
    integer, intent(out) :: status     !! HM_OK or HM_ERR_NPROPS, _BAD_MODEL, _BAD_PARAMETER
    integer, intent(out) :: bad        !! offending PROPS index (0 if none)
    bad = 0
    if (size(props) < 1) then
      status = HM_ERR_NPROPS
      return
    end if
    if (.not. props(1) == real(model, wp)) then
      status = HM_ERR_BAD_MODEL
      bad = 1
      return
    end if
    status = HM_OK
    if (size(props) < n) then
      status = HM_ERR_NPROPS
      return
    end if
    bad = first_nonfinite(props, 1, n)
    if (bad /= 0) status = HM_ERR_BAD_PARAMETER
  end subroutine check_model_props
  !> Row i of a model's table of names, units and meanings ('' when i is out of range).
  pure subroutine table_row(i, names, units, descs, name, unit, desc)
    integer, intent(in) :: i                        !! row (PROPS or STATEV index)
    character(len=*), intent(in) :: names(:)        !! the table's names
    character(len=*), intent(in) :: units(:)        !! units
    character(len=*), intent(in) :: descs(:)        !! meanings
    character(len=PROP_NAME_LEN), intent(out) :: name  !! row i: name
    character(len=PROP_UNIT_LEN), intent(out) :: unit  !! unit
    character(len=PROP_DESC_LEN), intent(out) :: desc  !! meaning
    name = ''
    unit = ''
    desc = ''
    if (i < 1 .or. i > size(names)) return
    name = names(i)
    unit = units(i)
    desc = descs(i)
  end subroutine table_row

  !> The first of PROPS(i0:i1) (as far as PROPS goes) that is not finite, 0 if none.
  pure integer function first_nonfinite(props, i0, i1) result(bad)
    real(wp), intent(in) :: props(:)   !! PROPS
    integer, intent(in) :: i0, i1      !! range of indices
    integer :: i
    bad = 0
    do i = i0, min(i1, size(props))
      if (.not. finite(props(i))) then
        bad = i
        return
      end if
    end do
  end function first_nonfinite

  !> DE_MAX as given: 0 (the default) or within [DE_MAX_MIN, DE_MAX_MAX].
  pure logical function de_max_ok(x)
    real(wp), intent(in) :: x  !! PROPS value of DE_MAX
    de_max_ok = x == 0.0_wp .or. (x >= DE_MAX_MIN .and. x <= DE_MAX_MAX)
  end function de_max_ok
  !> Smallest DE_SUB accepted with a given DE_MAX (as given, 0 = default): an increment of
  !> DE_MAX must not need more than MAX_SUB sub-increments, and never below DE_SUB_MIN.
  pure real(wp) function de_sub_min_for(de_max)
    real(wp), intent(in) :: de_max  !! PROPS value of DE_MAX (0: the default)
    real(wp) :: dm
    dm = de_max
    if (dm == 0.0_wp) dm = DE_MAX_DEFAULT
    de_sub_min_for = max(DE_SUB_MIN, dm*(1.0_wp - SUB_SLACK)/real(MAX_SUB, wp))
  end function de_sub_min_for
  !> DE_SUB as given (0 = the model's default) is honoured for every accepted increment.
  pure logical function substeps_ok(x, default, de_max)
    real(wp), intent(in) :: x        !! PROPS value of DE_SUB
    real(wp), intent(in) :: default  !! the model's default DE_SUB
    real(wp), intent(in) :: de_max   !! PROPS value of DE_MAX (0: the default)
    real(wp) :: ds
    ds = x
    if (ds == 0.0_wp) ds = default
    substeps_ok = x >= 0.0_wp .and. ds >= de_sub_min_for(de_max)
  end function substeps_ok
  !> Name of STATEV(i) in a layout of a header and blocks of ndir entries each.
  pure function layout_name(i, ndir, header, blocks) result(name)
    integer, intent(in) :: i, ndir                 !! STATEV index, directions
    character(len=*), intent(in) :: header(:)      !! names of the header entries
    character(len=*), intent(in) :: blocks(0:)     !! names of the per-direction blocks
    character(len=STATE_NAME_LEN) :: name
    integer :: ib, k, nh
    character(len=6) :: num
    name = ''
    nh = size(header)
    if (i >= 1 .and. i <= nh) then
      name = header(i)
    else if (i > nh .and. i <= nh + size(blocks)*ndir) then
      ib = (i - nh - 1)/ndir
      k = i - nh - ib*ndir
      write (num, '(i4.3)') k
      name = trim(blocks(ib))//'_'//adjustl(num)
    end if
  end function layout_name
  !> True if `statev` is an initialised state of model `model` with `ndir` directions
  !> (INIT = 1, MODEL, NDIR in the shared header; both layouts start with them).
  pure logical function state_header_ok(statev, model, ndir)
    real(wp), intent(in) :: statev(:)  !! STATEV, at least the three header entries
    integer, intent(in) :: model       !! model id expected
    integer, intent(in) :: ndir        !! number of directions expected
    state_header_ok = size(statev) >= S_NDIR
    if (.not. state_header_ok) return
    state_header_ok = statev(S_INIT) == 1.0_wp .and. statev(S_MODEL) == real(model, wp) &
                      .and. statev(S_NDIR) == real(ndir, wp)
  end function state_header_ok
  !> The checks every model makes before an update, in this order: enough STATEV, a finite
  !> strain increment, not above DE_MAX; then either the first call (first = .true.) or a
  !> state made by this model with this NDIR (its invariants are the model's own check).
  pure subroutine check_call(statev, need, model, ndir, deps, emax, de_max, first, status, info)
    real(wp), intent(in) :: statev(:)    !! STATEV
    integer, intent(in) :: need          !! STATEV entries the model needs
    integer, intent(in) :: model, ndir   !! model id and direction count of PROPS
    real(wp), intent(in) :: deps(:)      !! strain increment (components the model uses)
    real(wp), intent(in) :: emax         !! its largest principal magnitude
    real(wp), intent(in) :: de_max       !! DE_MAX
    logical, intent(out) :: first        !! STATEV(INIT) = 0: the state is to be built
    integer, intent(out) :: status       !! HM_OK or an HM_ERR_* code
    real(wp), intent(out) :: info(4)     !! details for the message
    info = 0.0_wp
    first = .false.
    status = HM_OK
    if (size(statev) < need) then
      status = HM_ERR_NSTATV
      info = [real(size(statev), wp), real(need, wp), real(ndir, wp), 0.0_wp]
    ! (finite() written out: it is not inlined across modules)
    else if (.not. all(abs(deps) <= huge(deps))) then
      status = HM_ERR_NONFINITE_STRAIN
    else if (emax > de_max) then
      status = HM_ERR_INCREMENT_TOO_LARGE
      info(1:2) = [emax, de_max]
    else if (statev(S_INIT) == 0.0_wp) then
      first = .true.
    else if (statev(S_INIT) /= 1.0_wp .or. statev(S_MODEL) /= real(model, wp)) then
      status = HM_ERR_STATE
      info(1:3) = [1.0_wp, statev(S_INIT), statev(S_MODEL)]
    else if (statev(S_NDIR) /= real(ndir, wp)) then
      status = HM_ERR_STATE
      info(1:3) = [2.0_wp, statev(S_NDIR), real(ndir, wp)]
    end if
  end subroutine check_call
  !> Details for the message of a PROPS validation failure.
  pure function params_info(props, status, bad, nneeded) result(info)
    real(wp), intent(in) :: props(:)
    integer, intent(in) :: status      !! the validation's status
    integer, intent(in) :: bad         !! offending PROPS index
    integer, intent(in) :: nneeded     !! PROPS entries the model needs
    real(wp) :: info(4)
    info = 0.0_wp
    select case (status)
    case (HM_ERR_NPROPS)
      info(1) = real(size(props), wp)
      info(2) = real(nneeded, wp)
    case (HM_ERR_BAD_MODEL)
      if (size(props) >= 1) info(1) = props(1)
    case (HM_ERR_BAD_PARAMETER)
      info(1) = real(bad, wp)
      info(2) = props(bad)
    case default
      ! (no details)
    end select
  end function params_info
  !> PROPS(i), or 0 when PROPS is shorter.
  pure real(wp) function prop(props, i)
    real(wp), intent(in) :: props(:)  !! PROPS
    integer, intent(in) :: i          !! index
    prop = 0.0_wp
    if (i >= 1 .and. i <= size(props)) prop = props(i)
  end function prop
  !> Messages that do not depend on the model (the models' message functions fall back on it).
  function common_message(status, info) result(msg)
    integer, intent(in) :: status      !! HM_* code
    real(wp), intent(in) :: info(4)    !! details returned with it
    character(len=HM_MSG_LEN) :: msg
    select case (status)
    case (HM_OK)
      msg = 'ok'
    case (HM_ERR_NONFINITE_STRAIN)
      msg = 'the strain increment contains NaN or Inf (a diverging host iteration?): '// &
            'increment refused, stress and state unchanged; cut the time step back'
    case (HM_ERR_INCREMENT_TOO_LARGE)
      msg = 'strain increment too large: principal magnitude '//num(info(1), 4)// &
            ' exceeds DE_MAX = '//num(info(2), 4)//'; increment refused, cut the time step '// &
            'back (or raise DE_MAX in PROPS)'
    case default
      write (msg, '(a,i0)') 'unknown status code ', status
    end select
  end function common_message
  !> The range of DE_SUB for a DE_MAX (as given in PROPS).
  function de_sub_range(de_max) result(txt)
    real(wp), intent(in) :: de_max  !! PROPS value of DE_MAX (0: the default)
    character(len=RANGE_LEN) :: txt
    txt = 'must be 0 (the model''s default) or at least '//num(de_sub_min_for(de_max), 3)// &
          ': an increment of DE_MAX must not need more than '//num(real(MAX_SUB, wp))// &
          ' sub-increments (raise DE_SUB or lower DE_MAX)'
  end function de_sub_range
  !> The range of DE_MAX.
  function de_max_range() result(txt)
    character(len=RANGE_LEN) :: txt
    txt = 'must be 0 (the default, 0.05) or in ['//num(DE_MAX_MIN)//', '//num(DE_MAX_MAX)//']'
  end function de_max_range

  !> PROPS(i) out of range: its name, value and the range that works (both from the model).
  function bad_parameter_message(info, name, rng) result(msg)
    real(wp), intent(in) :: info(4)          !! (index, value)
    character(len=*), intent(in) :: name     !! the entry's name
    character(len=*), intent(in) :: rng      !! the range that works
    character(len=HM_MSG_LEN) :: msg
    msg = 'material constant PROPS('//num(info(1))//') = '//trim(name)//' = '// &
          num(info(2), 6)//' is out of range: '//trim(rng)
  end function bad_parameter_message

  !> STATEV refused: not of this model, another NDIR, or a corrupt entry (named by the model,
  !> with the invariants of its state).
  function state_message(info, entry, invariants) result(msg)
    real(wp), intent(in) :: info(4)            !! (kind, ...) as set by check_call and the models
    character(len=*), intent(in) :: entry      !! name of the corrupt entry (kind 3)
    character(len=*), intent(in) :: invariants !! the state's invariants, for kind 3
    character(len=HM_MSG_LEN) :: msg
    select case (nint(max(0.0_wp, min(9.0_wp, info(1)))))
    case (1)
      msg = 'STATEV is not a state of this model (INIT = '//num(info(2))//', MODEL = '// &
            num(info(3))//'); start from zero state variables'
    case (2)
      msg = 'STATEV was built for NDIR = '//num(info(2))//' but PROPS has NDIR = '// &
            num(info(3))//'; NDIR cannot change during an analysis'
    case (3)
      msg = 'STATEV is corrupt: STATEV('//num(info(2))//') = '//trim(entry)// &
            ' = '//num(info(3), 6)//' breaks an invariant of the state ('//trim(invariants)// &
            '); the state was not made by this model, or was overwritten'
    case default
      msg = 'STATEV does not hold an initialised state of this model and NDIR, or is '// &
            'corrupt; start from zero state variables'
    end select
  end function state_message

  !> The STATEV index of a corrupt-state report (info(2) of kind 3), 0 if out of range.
  pure integer function state_entry(info)
    real(wp), intent(in) :: info(4)  !! details of an HM_ERR_STATE report
    state_entry = 0
    if (info(1) == 3.0_wp .and. info(2) >= 1.0_wp .and. info(2) < 1.0e7_wp) state_entry = nint(info(2))
  end function state_entry

  !> The PROPS index of a bad-parameter report (info(1)), 0 if out of range.
  pure integer function prop_entry(info, props)
    real(wp), intent(in) :: info(4)   !! details of an HM_ERR_BAD_PARAMETER report
    real(wp), intent(in) :: props(:)  !! PROPS of the call
    prop_entry = 0
    if (info(1) >= 1.0_wp .and. info(1) <= real(size(props), wp)) prop_entry = nint(info(1))
  end function prop_entry

end module hm_checks
