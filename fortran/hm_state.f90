!> STATEV layout of every model: the only place that knows STATEV index numbers.
!>
!> H-microdirectional model (MODEL = 1): a header, then five blocks of NDIR values each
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
!> Microdirectional model (MODEL = 2): a header of 18 values, then four blocks of NDIR values.
!> Directional forces are scaled, g = 2 r_g N_v F (stress units, see hm_contact).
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
module hm_state
  use hm_kinds, only: wp, finite
  use, intrinsic :: iso_fortran_env, only: int64
  implicit none
  private

  integer, parameter, public :: IS_INIT = 1, IS_MODEL = 2, IS_NDIR = 3, IS_VOID = 4, &
                                IS_FRAC_SLIDE = 5, IS_FRAC_OPEN = 6, IS_NSUB = 7
  integer, parameter, public :: NHEADER_HMICRO = 7     !! header length of the H-model state
  integer, parameter, public :: NBLOCK_HMICRO = 5      !! per-direction blocks of the H-model
  integer, parameter, public :: IB_COSA = 0, IB_SINA = 1, IB_T1 = 2, IB_L1 = 3, IB_L2 = 4
  integer, parameter, public :: IB_W = 5               !! cohort weights (renewal only)
  integer, parameter, public :: STATE_NAME_LEN = 12

  character(len=STATE_NAME_LEN), parameter :: header_names(NHEADER_HMICRO) = &
       [character(len=STATE_NAME_LEN) :: 'INIT', 'MODEL', 'NDIR', 'VOID_RATIO', 'FRAC_SLIDE', &
        'FRAC_OPEN', 'NSUB']
  character(len=4), parameter :: block_names(0:NBLOCK_HMICRO) = &
       [character(len=4) :: 'COSA', 'SINA', 'T1', 'L1', 'L2', 'W']

  integer, parameter, public :: JS_NCONT = 4, JS_FRAC_SLIDE = 5, JS_FRAC_OPEN = 6, JS_NSUB = 7, &
                                JS_FRAC_CONE = 8, JS_EPS = 9, JS_AXIS = 15, JS_HAS_CONE = 18
  integer, parameter, public :: NHEADER_MICRODIR = 18   !! header length of the microdir state
  integer, parameter, public :: NBLOCK_MICRODIR = 4     !! per-direction blocks of the microdir state
  integer, parameter, public :: JB_GN = 0, JB_GT1 = 1, JB_GT2 = 2, JB_OMEGA = 3

  character(len=STATE_NAME_LEN), parameter :: md_header_names(NHEADER_MICRODIR) = &
       [character(len=STATE_NAME_LEN) :: 'INIT', 'MODEL', 'NDIR', 'NCONT', 'FRAC_SLIDE', &
        'FRAC_OPEN', 'NSUB', 'FRAC_CONE', 'EPS11', 'EPS22', 'EPS33', 'EPS12', 'EPS13', 'EPS23', &
        'AXIS1', 'AXIS2', 'AXIS3', 'HAS_CONE']
  character(len=5), parameter :: md_block_names(0:NBLOCK_MICRODIR - 1) = &
       [character(len=5) :: 'GN', 'GT1', 'GT2', 'OMEGA']

  public :: nstatv_hmicro, block_start, state_name
  public :: nstatv_microdir, md_block_start, md_state_name
  public :: state_header_ok, hmodel_state_ok, microdir_state_ok

  !> Tolerance on cos^2 + sin^2 = 1 of a stored opening angle (the update renormalises the
  !> pair to round-off every call, so anything larger is a corrupt state).
  real(wp), parameter :: UNIT_TOL = 1.0e-8_wp
  !> Relative slack of the Coulomb bound |g_t|^2 <= (tan(phi_g) g_n)^2 of a stored
  !> microdirectional state (the contact law puts sliding forces on the bound to round-off)
  real(wp), parameter :: COULOMB_TOL = 1.0e-8_wp

contains

  !> Number of state variables the H-model needs for `ndir` directions and `ncoh` cohorts
  !> per direction (1, the default: no renewal, no weight block).
  pure integer function nstatv_hmicro(ndir, ncoh)
    integer, intent(in) :: ndir            !! number of directions
    integer, intent(in), optional :: ncoh  !! cohorts per direction (-)
    integer :: nc
    nc = 1
    if (present(ncoh)) nc = ncoh
    if (nc <= 1) then
      nstatv_hmicro = NHEADER_HMICRO + NBLOCK_HMICRO*ndir
    else
      nstatv_hmicro = NHEADER_HMICRO + (NBLOCK_HMICRO + 1)*nc*ndir
    end if
  end function nstatv_hmicro

  !> First STATEV index of block `ib` (IB_COSA ... IB_L2).
  pure integer function block_start(ib, ndir)
    integer, intent(in) :: ib    !! block id
    integer, intent(in) :: ndir  !! number of directions
    block_start = NHEADER_HMICRO + ib*ndir + 1
  end function block_start

  !> Name of STATEV(i) for `ndir` directions, e.g. 'VOID_RATIO' or 'T1_017'; with `ncoh` > 1
  !> cohorts (renewal) 'T1_2_017' is T1 of cohort 2 of direction 17, 'W_1_017' its weight.
  pure function state_name(i, ndir, ncoh) result(name)
    integer, intent(in) :: i     !! STATEV index
    integer, intent(in) :: ndir  !! number of directions
    integer, intent(in), optional :: ncoh  !! cohorts per direction (-)
    character(len=STATE_NAME_LEN) :: name
    integer :: nc, ib, j, c, k
    character(len=6) :: num
    nc = 1
    if (present(ncoh)) nc = ncoh
    if (nc <= 1) then
      name = layout_name(i, ndir, header_names, block_names(0:NBLOCK_HMICRO - 1))
      return
    end if
    name = ''
    if (i >= 1 .and. i <= NHEADER_HMICRO) then
      name = header_names(i)
    else if (i > NHEADER_HMICRO .and. i <= nstatv_hmicro(ndir, nc)) then
      ib = (i - NHEADER_HMICRO - 1)/(nc*ndir)
      j = i - NHEADER_HMICRO - ib*nc*ndir
      c = (j - 1)/ndir + 1
      k = j - (c - 1)*ndir
      write (num, '(i4.3)') k
      name = trim(block_names(ib))//'_'//achar(48 + min(c, 9))//'_'//adjustl(num)
    end if
  end function state_name

  !> Name of STATEV(i) in a layout of a header and blocks of ndir entries each.
  pure function layout_name(i, ndir, header, blocks) result(name)
    integer, intent(in) :: i, ndir
    character(len=*), intent(in) :: header(:), blocks(0:)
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

  !> Number of state variables the microdirectional model needs for `ndir` directions.
  pure integer function nstatv_microdir(ndir)
    integer, intent(in) :: ndir  !! number of directions
    nstatv_microdir = NHEADER_MICRODIR + NBLOCK_MICRODIR*ndir
  end function nstatv_microdir

  !> First STATEV index of block `ib` (JB_GN ... JB_OMEGA) of the microdirectional model.
  pure integer function md_block_start(ib, ndir)
    integer, intent(in) :: ib    !! block id
    integer, intent(in) :: ndir  !! number of directions
    md_block_start = NHEADER_MICRODIR + ib*ndir + 1
  end function md_block_start

  !> Name of STATEV(i) of the microdirectional model, e.g. 'EPS11' or 'GN_017'.
  pure function md_state_name(i, ndir) result(name)
    integer, intent(in) :: i     !! STATEV index
    integer, intent(in) :: ndir  !! number of directions
    character(len=STATE_NAME_LEN) :: name
    name = layout_name(i, ndir, md_header_names, md_block_names)
  end function md_state_name

  !> True if `statev` is an initialised state of model `model` with `ndir` directions
  !> (INIT = 1, MODEL, NDIR in the shared header; both layouts start with them).
  pure logical function state_header_ok(statev, model, ndir)
    real(wp), intent(in) :: statev(:)  !! STATEV, at least the three header entries
    integer, intent(in) :: model       !! HM_MODEL_* id expected
    integer, intent(in) :: ndir        !! number of directions expected
    state_header_ok = size(statev) >= IS_NDIR
    if (.not. state_header_ok) return
    state_header_ok = statev(IS_INIT) == 1.0_wp .and. statev(IS_MODEL) == real(model, wp) &
                      .and. statev(IS_NDIR) == real(ndir, wp)
  end function state_header_ok

  !> Cheap invariants of an H-model state with `ndir` directions (header already checked),
  !> one pass over the blocks: every (COSA, SINA) a unit pair with SINA > 0 (0 < alpha < pi),
  !> lengths L1, L2 positive and finite, |T1| <= tmax (the Coulomb limit at the largest normal
  !> force a closed contact can carry, tan(phi_g) kn 2 rg), VOID_RATIO > -1, the fractions in
  !> [0, 1].
  !> Zeroed blocks, blocks laid out for another NDIR under a valid header, NaN and Inf fail.
  !> Returns the first bad STATEV index, 0 when the state is sound.
  !> With `ncoh` > 1 cohorts (renewal) the checks run over every cohort, and the weights are
  !> checked too: each finite and >= 0, those of every direction summing to > 0.
  pure integer function hmodel_state_ok(statev, ndir0, tmax, dmin, ncoh) result(bad)
    real(wp), intent(in) :: statev(:)  !! STATEV, at least nstatv_hmicro(ndir) entries
    integer, intent(in) :: ndir0       !! number of directions
    real(wp), intent(in) :: tmax       !! bound of |T1|: tan(phi_g) kn 2 rg (force)
    real(wp), intent(in) :: dmin       !! smallest branch length d1, d2 of a sound state (length)
    integer, intent(in), optional :: ncoh  !! cohorts per direction (-)
    integer :: k, ic, is, it, i1, i2, ndir, nc, iw, c0
    integer(int64) :: nbad
    real(wp) :: c, s, ws, a, b, dmin2, x
    bad = 0
    nc = 1
    if (present(ncoh)) nc = ncoh
    ! the blocks hold nc*ndir0 hexagons each (hm_state layout)
    ndir = ndir0*max(nc, 1)
    if (nc > 1) then
      iw = block_start(IB_W, ndir) - 1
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
    ic = block_start(IB_COSA, ndir) - 1
    is = block_start(IB_SINA, ndir) - 1
    it = block_start(IB_T1, ndir) - 1
    i1 = block_start(IB_L1, ndir) - 1
    i2 = block_start(IB_L2, ndir) - 1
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
    if (.not. (statev(IS_VOID) > -1.0_wp .and. statev(IS_VOID) <= huge(1.0_wp))) bad = IS_VOID
    if (.not. (statev(IS_FRAC_SLIDE) >= 0.0_wp .and. statev(IS_FRAC_SLIDE) <= 1.0_wp)) then
      bad = IS_FRAC_SLIDE
    end if
    if (.not. (statev(IS_FRAC_OPEN) >= 0.0_wp .and. statev(IS_FRAC_OPEN) <= 1.0_wp)) then
      bad = IS_FRAC_OPEN
    end if
    if (.not. (statev(IS_NSUB) >= 0.0_wp .and. statev(IS_NSUB) <= huge(1.0_wp))) bad = IS_NSUB
  end function hmodel_state_ok

  !> Cheap invariants of a microdirectional state with `ndir` directions (header already
  !> checked): forces GN, GT1, GT2 finite, OMEGA non-negative and finite, the accumulated strain
  !> finite, HAS_CONE 0 or 1 and the axis a unit vector when it is 1 (zero otherwise), NCONT
  !> non-negative, the fractions in [0, 1]. Returns the first bad STATEV index, 0 when sound.
  pure integer function microdir_state_ok(statev, ndir, mu) result(bad)
    real(wp), intent(in) :: statev(:)  !! STATEV, at least nstatv_microdir(ndir) entries
    integer, intent(in) :: ndir        !! number of directions
    real(wp), intent(in) :: mu         !! tan(phi_g): |g_t| <= mu max(g_n, 0) (-)
    integer :: k, ign, it1, it2, iom, nbad, i
    real(wp) :: a(3)
    bad = 0
    ign = md_block_start(JB_GN, ndir) - 1
    it1 = md_block_start(JB_GT1, ndir) - 1
    it2 = md_block_start(JB_GT2, ndir) - 1
    iom = md_block_start(JB_OMEGA, ndir) - 1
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
    do i = JS_EPS, JS_EPS + 5
      if (.not. finite(statev(i))) bad = i
    end do
    if (bad /= 0) return
    a = statev(JS_AXIS:JS_AXIS + 2)
    if (statev(JS_HAS_CONE) == 1.0_wp) then
      if (.not. abs(a(1)**2 + a(2)**2 + a(3)**2 - 1.0_wp) <= UNIT_TOL) bad = JS_AXIS
    else if (statev(JS_HAS_CONE) == 0.0_wp) then
      if (.not. all(a == 0.0_wp)) bad = JS_AXIS
    else
      bad = JS_HAS_CONE
    end if
    if (.not. (statev(JS_NCONT) >= 0.0_wp .and. finite(statev(JS_NCONT)))) bad = JS_NCONT
    do i = JS_FRAC_SLIDE, JS_FRAC_OPEN
      if (.not. (statev(i) >= 0.0_wp .and. statev(i) <= 1.0_wp + UNIT_TOL)) bad = i
    end do
    if (.not. (statev(JS_FRAC_CONE) >= 0.0_wp .and. statev(JS_FRAC_CONE) <= 1.0_wp + UNIT_TOL)) then
      bad = JS_FRAC_CONE
    end if
    if (.not. (statev(JS_NSUB) >= 0.0_wp .and. finite(statev(JS_NSUB)))) bad = JS_NSUB
  end function microdir_state_ok

end module hm_state
