!> STATEV layout of the H-microdirectional model (MODEL = 1): the only place that knows its
!> STATEV index numbers. A header (the common INIT, MODEL, NDIR of material/hm_checks, then the
!> model's own), then five blocks of NDIR values each
!> (structure of arrays, so that the per-direction loop reads contiguous memory).
!>
!> | index                  | name        | unit   | meaning                                        |
!> |------------------------|-------------|--------|------------------------------------------------|
!> | 1                      | INIT        | -      | 0 before the first call, 1 once initialised    |
!> | 2                      | MODEL       | -      | model id the state was made for                |
!> | 3                      | NDIR        | -      | direction count the state was made for         |
!> | 4                      | VOID_RATIO  | -      | global void ratio (areas, Eq. 24 generalised)  |
!> | 5                      | FRAC_SLIDE  | -      | fraction of hexagons whose contact 1 slides    |
!> | 6                      | FRAC_OPEN   | -      | fraction of hexagons carrying no force (open)  |
!> | 7                      | NSUB        | -      | sub-increments used by the last call           |
!> | 8 + 0*NDIR .. 7+1*NDIR | COSA_k      | -      | cos(alpha) of hexagon k                        |
!> | 8 + 1*NDIR .. 7+2*NDIR | SINA_k      | -      | sin(alpha) of hexagon k                        |
!> | 8 + 2*NDIR .. 7+3*NDIR | T1_k        | force  | tangential force T1 of contact 1 (Eq. 19)      |
!> | 8 + 3*NDIR .. 7+4*NDIR | L1_k        | length | hexagon length l1 along n (Eq. 15)             |
!> | 8 + 4*NDIR .. 7+5*NDIR | L2_k        | length | hexagon width l2 along t (Eq. 16)              |
!>
!> With hexagon renewal on (LAMBDA_H > 0, docs/critical_state.md) every direction holds
!> NCOH = NCOH_RENEW cohorts of hexagons: the five blocks hold NCOH*NDIR values each, cohort
!> by cohort (entry (c - 1)*NDIR + k of a block is cohort c of direction k), and a sixth
!> block W_c_k of NCOH*NDIR cohort weights follows (the number of hexagons of the cohort
!> relative to the initial number along that direction; cohort 1 starts at 1, the others at 0):
!> NSTATV = 7 + 6*NCOH*NDIR. With LAMBDA_H = 0, NCOH = 1 and there is no weight block:
!> NSTATV = 7 + 5*NDIR, the paper model's layout unchanged.
!>
!> The normal forces are not stored: N1 = kn (2 rg - d1), N2 = kn (2 rg - d2) with
!> d1 = l2/(2 sin alpha), d2 = l1 - 2 d1 cos alpha (Eqs 15-18, overlaps tracked exactly).
!>
module hmod_state
  use hm_kinds, only: wp, finite
  use, intrinsic :: iso_fortran_env, only: int64
  use hm_checks, only: S_INIT, S_MODEL, S_NDIR, STATE_NAME_LEN, STATE_UNIT_LEN, STATE_DESC_LEN, &
                       UNIT_TOL, layout_name
  implicit none
  private

  integer, parameter, public :: HS_VOID = 4, &
                                HS_FRAC_SLIDE = 5, HS_FRAC_OPEN = 6, HS_NSUB = 7
  integer, parameter, public :: HMOD_NHEADER = 7     !! header length of the H-model state
  integer, parameter, public :: HMOD_NBLOCK = 5      !! per-direction blocks of the H-model
  integer, parameter, public :: HB_COSA = 0, HB_SINA = 1, HB_T1 = 2, HB_L1 = 3, HB_L2 = 4
  integer, parameter, public :: HB_W = 5               !! cohort weights (renewal only)

  character(len=STATE_NAME_LEN), parameter :: header_names(HMOD_NHEADER) = &
       [character(len=STATE_NAME_LEN) :: 'INIT', 'MODEL', 'NDIR', 'VOID_RATIO', 'FRAC_SLIDE', &
        'FRAC_OPEN', 'NSUB']
  character(len=4), parameter :: block_names(0:HMOD_NBLOCK) = &
       [character(len=4) :: 'COSA', 'SINA', 'T1', 'L1', 'L2', 'W']


  !> units and meanings of the header entries and of the blocks
  character(len=STATE_UNIT_LEN), parameter :: header_units(HMOD_NHEADER) = &
       [character(len=STATE_UNIT_LEN) :: '-', '-', '-', '-', '-', '-', '-']
  character(len=STATE_DESC_LEN), parameter :: header_descs(HMOD_NHEADER) = &
       [character(len=STATE_DESC_LEN) :: '0 before the first call, 1 once initialised', &
        'model id the state was made for (1)', 'direction count the state was made for', &
        'global void ratio (areas of the hexagons, Eq. 24 generalised)', &
        'fraction of hexagons whose contact 1 slides', &
        'fraction of hexagons carrying no force (open)', 'sub-increments used by the last call']
  character(len=STATE_UNIT_LEN), parameter :: block_units(0:HMOD_NBLOCK) = &
       [character(len=STATE_UNIT_LEN) :: '-', '-', 'force', 'length', 'length', '-']
  character(len=STATE_DESC_LEN), parameter :: block_descs(0:HMOD_NBLOCK) = &
       [character(len=STATE_DESC_LEN) :: 'cos(alpha) of the hexagon (opening angle, Eq. 24)', &
        'sin(alpha) of the hexagon', 'tangential force T1 of contact 1 (Eq. 19)', &
        'hexagon length l1 along n (Eq. 15)', 'hexagon width l2 along t (Eq. 16)', &
        'cohort weight: hexagons of the cohort per initial hexagon (renewal)']

  public :: hmod_nstatv, hmod_block_start, hmod_state_name, hmod_state_info, hmod_state_ok

contains

  !> Number of state variables the H-model needs for `ndir` directions and `ncoh` cohorts
  !> per direction (1, the default: no renewal, no weight block).
  pure integer function hmod_nstatv(ndir, ncoh)
    integer, intent(in) :: ndir            !! number of directions
    integer, intent(in), optional :: ncoh  !! cohorts per direction (-)
    integer :: nc
    nc = 1
    if (present(ncoh)) nc = ncoh
    if (nc <= 1) then
      hmod_nstatv = HMOD_NHEADER + HMOD_NBLOCK*ndir
    else
      hmod_nstatv = HMOD_NHEADER + (HMOD_NBLOCK + 1)*nc*ndir
    end if
  end function hmod_nstatv
  !> First STATEV index of block `ib` (HB_COSA ... HB_L2).
  pure integer function hmod_block_start(ib, ndir)
    integer, intent(in) :: ib    !! block id
    integer, intent(in) :: ndir  !! number of directions
    hmod_block_start = HMOD_NHEADER + ib*ndir + 1
  end function hmod_block_start
  !> Name of STATEV(i) for `ndir` directions, e.g. 'VOID_RATIO' or 'T1_017'; with `ncoh` > 1
  !> cohorts (renewal) 'T1_2_017' is T1 of cohort 2 of direction 17, 'W_1_017' its weight.
  pure function hmod_state_name(i, ndir, ncoh) result(name)
    integer, intent(in) :: i     !! STATEV index
    integer, intent(in) :: ndir  !! number of directions
    integer, intent(in), optional :: ncoh  !! cohorts per direction (-)
    character(len=STATE_NAME_LEN) :: name
    integer :: nc, ib, j, c, k
    character(len=6) :: num
    nc = 1
    if (present(ncoh)) nc = ncoh
    if (nc <= 1) then
      name = layout_name(i, ndir, header_names, block_names(0:HMOD_NBLOCK - 1))
      return
    end if
    name = ''
    if (i >= 1 .and. i <= HMOD_NHEADER) then
      name = header_names(i)
    else if (i > HMOD_NHEADER .and. i <= hmod_nstatv(ndir, nc)) then
      ib = (i - HMOD_NHEADER - 1)/(nc*ndir)
      j = i - HMOD_NHEADER - ib*nc*ndir
      c = (j - 1)/ndir + 1
      k = j - (c - 1)*ndir
      write (num, '(i4.3)') k
      name = trim(block_names(ib))//'_'//achar(48 + min(c, 9))//'_'//adjustl(num)
    end if
  end function hmod_state_name
  !> Cheap invariants of an H-model state with `ndir` directions (header already checked),
  !> one pass over the blocks: every (COSA, SINA) a unit pair with SINA > 0 (0 < alpha < pi),
  !> lengths L1, L2 positive and finite, |T1| <= tmax (the Coulomb limit at the largest normal
  !> force a closed contact can carry, tan(phi_g) kn 2 rg), VOID_RATIO in (-1, vmax], the
  !> fractions in [0, 1].
  !> Zeroed blocks, blocks laid out for another NDIR under a valid header, NaN and Inf fail.
  !> Returns the first bad STATEV index, 0 when the state is sound.
  !> With `ncoh` > 1 cohorts (renewal) the checks run over every cohort, and the weights are
  !> checked too: each finite and >= 0, those of every direction summing to > 0.
  pure integer function hmod_state_ok(statev, ndir0, tmax, dmin, ncoh, vmax) result(bad)
    real(wp), intent(in) :: statev(:)  !! STATEV, at least hmod_nstatv(ndir) entries
    integer, intent(in) :: ndir0       !! number of directions
    real(wp), intent(in) :: tmax       !! bound of |T1|: tan(phi_g) kn 2 rg (force)
    real(wp), intent(in) :: dmin       !! smallest branch length d1, d2 of a sound state (length)
    integer, intent(in), optional :: ncoh  !! cohorts per direction (-)
    real(wp), intent(in), optional :: vmax  !! largest VOID_RATIO of a sound state (default huge)
    integer :: k, ic, is, it, i1, i2, ndir, nc, iw, c0
    integer(int64) :: nbad
    real(wp) :: c, s, ws, a, b, dmin2, x
    real(wp) :: wsk(ndir0)
    bad = 0
    nc = 1
    if (present(ncoh)) nc = ncoh
    ! the blocks hold nc*ndir0 hexagons each (this layout)
    ndir = ndir0*max(nc, 1)
    if (nc > 1) then
      iw = hmod_block_start(HB_W, ndir) - 1
      ! vectorised passes first (every weight finite and >= 0, counted; the weights of each
      ! direction summed cohort by cohort), the loop that finds the entry only on the way out
      nbad = 0
      do k = 1, ndir
        x = merge(1.0_wp, 0.0_wp, statev(iw + k) >= 0.0_wp)
        x = merge(x, 0.0_wp, statev(iw + k) <= huge(1.0_wp))
        nbad = nbad + merge(0_int64, 1_int64, x > 0.0_wp)
      end do
      wsk(1:ndir0) = statev(iw + 1:iw + ndir0)
      do c0 = 1, nc - 1
        wsk(1:ndir0) = wsk(1:ndir0) + statev(iw + c0*ndir0 + 1:iw + (c0 + 1)*ndir0)
      end do
      do k = 1, ndir0
        nbad = nbad + merge(0_int64, 1_int64, wsk(k) > 0.0_wp)
      end do
      if (nbad > 0) then
      do k = 1, ndir0
        ws = 0.0_wp
        do c0 = 0, nc - 1
          if (.not. (statev(iw + c0*ndir0 + k) >= 0.0_wp .and. &
                     statev(iw + c0*ndir0 + k) <= huge(1.0_wp))) then
            bad = iw + c0*ndir0 + k
            return
          end if
          ws = ws + statev(iw + c0*ndir0 + k)
        end do
        if (.not. ws > 0.0_wp) then
          bad = iw + k
          return
        end if
      end do
      end if
    end if
    ic = hmod_block_start(HB_COSA, ndir) - 1
    is = hmod_block_start(HB_SINA, ndir) - 1
    it = hmod_block_start(HB_T1, ndir) - 1
    i1 = hmod_block_start(HB_L1, ndir) - 1
    i2 = hmod_block_start(HB_L2, ndir) - 1
    ! Branch-free, so that the loop vectorises. The tests of a hexagon are chained in one value
    ! (x stays 1 while every test holds; merge is a select, not a branch, and the chain lets
    ! the compiler combine the tests as masks) and counted once, in a 64-bit count: one lane
    ! per hexagon like the doubles' (a count per test, or a 32-bit count, repacks the masks at
    ! every test, which cost more than the tests). Every test is written so that NaN fails it:
    ! NaN in c, s or T1 fails its own test; NaN or Inf in a length makes L1 + L2 non-finite
    ! (min() need not see a NaN). dmin2*s is 2*s*dmin exactly (both one rounding of the product).
    dmin2 = 2.0_wp*dmin
    nbad = 0
    do k = 1, ndir
      c = statev(ic + k)
      s = statev(is + k)
      a = statev(i1 + k)
      b = statev(i2 + k)
      x = merge(1.0_wp, 0.0_wp, abs(c*c + s*s - 1.0_wp) <= UNIT_TOL)
      x = merge(x, 0.0_wp, min(s, a, b) > 0.0_wp)
      x = merge(x, 0.0_wp, abs(statev(it + k)) <= tmax)
      x = merge(x, 0.0_wp, a + b <= huge(c))
      x = merge(x, 0.0_wp, b >= dmin2*s)
      x = merge(x, 0.0_wp, s*a - c*b >= s*dmin)
      nbad = nbad + merge(0_int64, 1_int64, x > 0.0_wp)
    end do
    if (nbad > 0) then
      ! the first offending entry, for the message (only on the way out)
      do k = 1, ndir
        c = statev(ic + k)
        s = statev(is + k)
        if (.not. abs(c*c + s*s - 1.0_wp) <= UNIT_TOL) bad = ic + k
        if (bad == 0 .and. .not. s > 0.0_wp) bad = is + k
        if (bad == 0 .and. .not. abs(statev(it + k)) <= tmax) bad = it + k
        if (bad == 0 .and. .not. (statev(i1 + k) > 0.0_wp .and. finite(statev(i1 + k)))) bad = i1 + k
        if (bad == 0 .and. .not. (statev(i2 + k) > 0.0_wp .and. finite(statev(i2 + k)))) bad = i2 + k
        ! branch lengths d1 = L2/(2 SINA), d2 = L1 - 2 d1 COSA of at least dmin
        if (bad == 0 .and. .not. statev(i2 + k) >= 2.0_wp*s*dmin) bad = i2 + k
        if (bad == 0 .and. .not. s*statev(i1 + k) - c*statev(i2 + k) >= s*dmin) bad = i1 + k
        if (bad /= 0) return
      end do
    end if
    ! (bounds written out: finite() is not inlined across modules)
    x = huge(1.0_wp)
    if (present(vmax)) x = vmax
    if (.not. (statev(HS_VOID) > -1.0_wp .and. statev(HS_VOID) <= x)) bad = HS_VOID
    if (.not. (statev(HS_FRAC_SLIDE) >= 0.0_wp .and. statev(HS_FRAC_SLIDE) <= 1.0_wp)) then
      bad = HS_FRAC_SLIDE
    end if
    if (.not. (statev(HS_FRAC_OPEN) >= 0.0_wp .and. statev(HS_FRAC_OPEN) <= 1.0_wp)) then
      bad = HS_FRAC_OPEN
    end if
    if (.not. (statev(HS_NSUB) >= 0.0_wp .and. statev(HS_NSUB) <= huge(1.0_wp))) bad = HS_NSUB
  end function hmod_state_ok

  !> Name, unit and meaning of STATEV(i) for `ndir` directions and `ncoh` cohorts.
  pure subroutine hmod_state_info(i, ndir, ncoh, name, unit, desc)
    integer, intent(in) :: i                                !! STATEV index
    integer, intent(in) :: ndir                             !! number of directions
    integer, intent(in) :: ncoh                             !! cohorts per direction (1: no renewal)
    character(len=STATE_NAME_LEN), intent(out) :: name      !! e.g. 'VOID_RATIO', 'T1_017'
    character(len=STATE_UNIT_LEN), intent(out) :: unit      !! unit ('-', 'force', 'length')
    character(len=STATE_DESC_LEN), intent(out) :: desc      !! meaning
    integer :: nc, ib
    nc = max(1, ncoh)
    name = hmod_state_name(i, ndir, nc)
    unit = ''
    desc = ''
    if (i >= 1 .and. i <= HMOD_NHEADER) then
      unit = header_units(i)
      desc = header_descs(i)
    else if (i > HMOD_NHEADER .and. i <= hmod_nstatv(ndir, nc)) then
      ib = (i - HMOD_NHEADER - 1)/(nc*ndir)
      unit = block_units(ib)
      desc = block_descs(ib)
    end if
  end subroutine hmod_state_info

end module hmod_state
