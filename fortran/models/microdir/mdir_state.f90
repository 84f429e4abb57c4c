!> STATEV layout of the microdirectional model (MODEL = 2): the only place that knows its STATEV
!> index numbers. A header of 18 values (the common INIT, MODEL, NDIR first), then four blocks
!> of NDIR values.
!> Directional forces are scaled, g = 2 r_g N_v F (stress units, see mdir_contact).
!>
!> | index                   | name        | unit   | meaning                                        |
!> |-------------------------|-------------|--------|------------------------------------------------|
!> | 1, 2, 3                 | INIT, MODEL, NDIR | - | as for MODEL = 1                              |
!> | 4                       | NCONT       | -      | contacts relative to the initial state, sum w omega |
!> | 5                       | FRAC_SLIDE  | -      | weight fraction of sliding contacts            |
!> | 6                       | FRAC_OPEN   | -      | weight fraction of open contacts (no force)    |
!> | 7                       | NSUB        | -      | sub-increments used by the last call           |
!> | 8                       | FRAC_CONE   | -      | weight fraction of directions in the cone      |
!> | 9 .. 14                 | EPS11..EPS23| -      | strain since the initial state, compression positive, engineering shear |
!> | 15 .. 17                | AXIS1..3    | -      | cone axis (major principal direction of EPS), 0 if none |
!> | 18                      | HAS_CONE    | -      | 1 when the cone is defined, else 0             |
!> | 19 + 0*NDIR ..          | GN_k        | stress | scaled normal force of direction k (< 0: gap)  |
!> | 19 + 1*NDIR ..          | GT1_k       | stress | scaled tangential force along t1               |
!> | 19 + 2*NDIR ..          | GT2_k       | stress | scaled tangential force along t2               |
!> | 19 + 3*NDIR ..          | OMEGA_k     | -      | contact density relative to the initial one    |
module mdir_state
  use hm_kinds, only: wp, finite
  use hm_checks, only: STATE_NAME_LEN, STATE_UNIT_LEN, STATE_DESC_LEN, UNIT_TOL, layout_name
  implicit none
  private

  integer, parameter, public :: MDS_NCONT = 4, MDS_FRAC_SLIDE = 5, MDS_FRAC_OPEN = 6, MDS_NSUB = 7, &
                                MDS_FRAC_CONE = 8, MDS_EPS = 9, MDS_AXIS = 15, MDS_HAS_CONE = 18
  integer, parameter, public :: MDIR_NHEADER = 18   !! header length of the microdir state
  integer, parameter, public :: MDIR_NBLOCK = 4     !! per-direction blocks of the microdir state
  integer, parameter, public :: MDB_GN = 0, MDB_GT1 = 1, MDB_GT2 = 2, MDB_OMEGA = 3

  character(len=STATE_NAME_LEN), parameter :: md_header_names(MDIR_NHEADER) = &
       [character(len=STATE_NAME_LEN) :: 'INIT', 'MODEL', 'NDIR', 'NCONT', 'FRAC_SLIDE', &
        'FRAC_OPEN', 'NSUB', 'FRAC_CONE', 'EPS11', 'EPS22', 'EPS33', 'EPS12', 'EPS13', 'EPS23', &
        'AXIS1', 'AXIS2', 'AXIS3', 'HAS_CONE']
  character(len=5), parameter :: md_block_names(0:MDIR_NBLOCK - 1) = &
       [character(len=5) :: 'GN', 'GT1', 'GT2', 'OMEGA']

  character(len=STATE_DESC_LEN), parameter :: md_header_descs(MDIR_NHEADER) = &
       [character(len=STATE_DESC_LEN) :: '0 before the first call, 1 once initialised', &
        'model id the state was made for (2)', 'direction count the state was made for', &
        'contacts relative to the initial state, sum of w omega', &
        'weight fraction of sliding contacts', 'weight fraction of open contacts (no force)', &
        'sub-increments used by the last call', 'weight fraction of directions in the cone', &
        'strain 11 since the initial state, compression positive', &
        'strain 22 since the initial state, compression positive', &
        'strain 33 since the initial state, compression positive', &
        'strain 12 (engineering) since the initial state', &
        'strain 13 (engineering) since the initial state', &
        'strain 23 (engineering) since the initial state', &
        'cone axis, component 1: major principal direction of the strain, 0 if none', &
        'cone axis, component 2', 'cone axis, component 3', &
        '1 when the cone axis is defined, else 0']
  character(len=STATE_UNIT_LEN), parameter :: md_block_units(0:MDIR_NBLOCK - 1) = &
       [character(len=STATE_UNIT_LEN) :: 'stress', 'stress', 'stress', '-']
  character(len=STATE_DESC_LEN), parameter :: md_block_descs(0:MDIR_NBLOCK - 1) = &
       [character(len=STATE_DESC_LEN) :: 'scaled normal force of the direction (< 0: gap)', &
        'scaled tangential force along t1', 'scaled tangential force along t2', &
        'contact density relative to the initial one']
  !> Relative slack of the Coulomb bound |g_t|^2 <= (tan(phi_g) g_n)^2 of a stored
  !> microdirectional state (the contact law puts sliding forces on the bound to round-off)
  real(wp), parameter :: COULOMB_TOL = 1.0e-8_wp


  public :: mdir_nstatv, mdir_block_start, mdir_state_name, mdir_state_info, mdir_state_ok

contains

  !> Number of state variables the microdirectional model needs for `ndir` directions.
  pure integer function mdir_nstatv(ndir)
    integer, intent(in) :: ndir  !! number of directions
    mdir_nstatv = MDIR_NHEADER + MDIR_NBLOCK*ndir
  end function mdir_nstatv
  !> First STATEV index of block `ib` (MDB_GN ... MDB_OMEGA) of the microdirectional model.
  pure integer function mdir_block_start(ib, ndir)
    integer, intent(in) :: ib    !! block id
    integer, intent(in) :: ndir  !! number of directions
    mdir_block_start = MDIR_NHEADER + ib*ndir + 1
  end function mdir_block_start
  !> Name of STATEV(i) of the microdirectional model, e.g. 'EPS11' or 'GN_017'.
  pure function mdir_state_name(i, ndir) result(name)
    integer, intent(in) :: i     !! STATEV index
    integer, intent(in) :: ndir  !! number of directions
    character(len=STATE_NAME_LEN) :: name
    name = layout_name(i, ndir, md_header_names, md_block_names)
  end function mdir_state_name
  !> Cheap invariants of a microdirectional state with `ndir` directions (header already
  !> checked): forces GN, GT1, GT2 finite, OMEGA non-negative and finite, the accumulated strain
  !> finite, HAS_CONE 0 or 1 and the axis a unit vector when it is 1 (zero otherwise), NCONT
  !> non-negative, the fractions in [0, 1]. Returns the first bad STATEV index, 0 when sound.
  pure integer function mdir_state_ok(statev, ndir, mu) result(bad)
    real(wp), intent(in) :: statev(:)  !! STATEV, at least mdir_nstatv(ndir) entries
    integer, intent(in) :: ndir        !! number of directions
    real(wp), intent(in) :: mu         !! tan(phi_g): |g_t| <= mu max(g_n, 0) (-)
    integer :: k, ign, it1, it2, iom, nbad, i
    real(wp) :: a(3)
    bad = 0
    ign = mdir_block_start(MDB_GN, ndir) - 1
    it1 = mdir_block_start(MDB_GT1, ndir) - 1
    it2 = mdir_block_start(MDB_GT2, ndir) - 1
    iom = mdir_block_start(MDB_OMEGA, ndir) - 1
    nbad = 0
    do k = 1, ndir
      nbad = nbad + merge(0, 1, abs(statev(ign + k)) <= huge(1.0_wp)) &
             + merge(0, 1, abs(statev(it1 + k)) <= huge(1.0_wp)) &
             + merge(0, 1, abs(statev(it2 + k)) <= huge(1.0_wp)) &
             + merge(0, 1, statev(iom + k) >= 0.0_wp) + merge(0, 1, statev(iom + k) <= huge(1.0_wp)) &
             + merge(0, 1, statev(it1 + k)**2 + statev(it2 + k)**2 <= &
                           (mu*max(statev(ign + k), 0.0_wp))**2*(1.0_wp + COULOMB_TOL))
    end do
    if (nbad > 0) then
      do k = 1, ndir
        if (.not. finite(statev(ign + k))) bad = ign + k
        if (bad == 0 .and. .not. finite(statev(it1 + k))) bad = it1 + k
        if (bad == 0 .and. .not. finite(statev(it2 + k))) bad = it2 + k
        if (bad == 0 .and. .not. (statev(iom + k) >= 0.0_wp .and. finite(statev(iom + k)))) then
          bad = iom + k
        end if
        if (bad == 0 .and. .not. statev(it1 + k)**2 + statev(it2 + k)**2 <= &
                                 (mu*max(statev(ign + k), 0.0_wp))**2*(1.0_wp + COULOMB_TOL)) then
          bad = it1 + k
        end if
        if (bad /= 0) return
      end do
    end if
    do i = MDS_EPS, MDS_EPS + 5
      if (.not. finite(statev(i))) bad = i
    end do
    if (bad /= 0) return
    a = statev(MDS_AXIS:MDS_AXIS + 2)
    if (statev(MDS_HAS_CONE) == 1.0_wp) then
      if (.not. abs(a(1)**2 + a(2)**2 + a(3)**2 - 1.0_wp) <= UNIT_TOL) bad = MDS_AXIS
    else if (statev(MDS_HAS_CONE) == 0.0_wp) then
      if (.not. all(a == 0.0_wp)) bad = MDS_AXIS
    else
      bad = MDS_HAS_CONE
    end if
    if (.not. (statev(MDS_NCONT) >= 0.0_wp .and. finite(statev(MDS_NCONT)))) bad = MDS_NCONT
    do i = MDS_FRAC_SLIDE, MDS_FRAC_OPEN
      if (.not. (statev(i) >= 0.0_wp .and. statev(i) <= 1.0_wp + UNIT_TOL)) bad = i
    end do
    if (.not. (statev(MDS_FRAC_CONE) >= 0.0_wp .and. statev(MDS_FRAC_CONE) <= 1.0_wp + UNIT_TOL)) then
      bad = MDS_FRAC_CONE
    end if
    if (.not. (statev(MDS_NSUB) >= 0.0_wp .and. finite(statev(MDS_NSUB)))) bad = MDS_NSUB
  end function mdir_state_ok

  !> Name, unit and meaning of STATEV(i) for `ndir` directions.
  pure subroutine mdir_state_info(i, ndir, name, unit, desc)
    integer, intent(in) :: i                                !! STATEV index
    integer, intent(in) :: ndir                             !! number of directions
    character(len=STATE_NAME_LEN), intent(out) :: name      !! e.g. 'NCONT', 'GN_017'
    character(len=STATE_UNIT_LEN), intent(out) :: unit      !! unit ('-', 'stress')
    character(len=STATE_DESC_LEN), intent(out) :: desc      !! meaning
    integer :: ib
    name = mdir_state_name(i, ndir)
    unit = ''
    desc = ''
    if (i >= 1 .and. i <= MDIR_NHEADER) then
      unit = '-'
      desc = md_header_descs(i)
    else if (i > MDIR_NHEADER .and. i <= mdir_nstatv(ndir)) then
      ib = (i - MDIR_NHEADER - 1)/ndir
      unit = md_block_units(ib)
      desc = md_block_descs(ib)
    end if
  end subroutine mdir_state_info

end module mdir_state
