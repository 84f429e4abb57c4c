!> PROPS layout of the H-microdirectional model (MODEL = 1), 2D, plane strain: the only place
!> that knows its PROPS index numbers. Any consistent unit system:
!>
!> | index | name    | unit           | meaning                                              | range            |
!> |-------|---------|----------------|------------------------------------------------------|------------------|
!> | 1     | MODEL   | -              | model id: 1 = H-microdirectional (2D)                | 1                |
!> | 2     | KN      | force/length   | normal contact stiffness k_n (Eqs 17-18)             | > 0              |
!> | 3     | KT      | force/length   | tangential contact stiffness k_t (Eq. 19)            | > 0              |
!> | 4     | PHI_G   | deg            | contact friction angle phi_g (Eq. 19)                | (0, 90)          |
!> | 5     | ALPHA0  | deg            | initial opening angle alpha_0 (Eq. 24)               | (0, 90)          |
!> | 6     | RG      | length         | grain radius r_g (free contact length 2 r_g)         | > 0              |
!> | 7     | NDIR    | -              | number of hexagon directions over [0, pi)            | 4 .. 720        |
!> | 8     | P0      | stress         | initial isotropic pressure (used if STRESS = 0)      | >= 0             |
!> | 9     | DE_SUB  | -              | largest strain sub-increment (0: default 1e-2)       | 0, >= DE_MAX/1e4 |
!> | 10    | DE_MAX  | -              | largest accepted strain increment (0: default 0.05)  | 0, [1e-6, 1]     |
!> | 11    | LAMBDA_H| -              | hexagon renewal rate (0: off, the paper model)       | [0, 1000]        |
!> | 12    | ALPHA_BIRTH | deg        | opening angle of new hexagons (0: from void ratio)   | 0, (0, 90)       |
!> | 13    | RENEW_RULE | -           | 0 as below; +1 packing, +2 open losses, +4 loaded    | 0-3, 5, 7        |
!>
!> PROPS 11 to 13 are optional [choice: decks written for the paper model keep working]: a
!> PROPS of 10 entries reads as LAMBDA_H = 0 (no renewal, docs/critical_state.md), one of 12
!> as RENEW_RULE = 0. RENEW_RULE (docs/critical_state.md#birth-rules-tried) is the sum of
!> RENEW_PACKING = 1 (births at the opening angle of a just-touching hexagon at the packing's
!> void ratio, which STATEV 4 then tracks; needs ALPHA_BIRTH = 0) and RENEW_LOSS_OPEN = 2 (in
!> dilative directions the open hexagons are lost first) and RENEW_LOADED = 4 (with
!> RENEW_PACKING only: the births carry the mean stress of the start of the increment instead
!> of just touching, hmod_physics:loaded_birth); 0 is the first rule (ALPHA_BIRTH, losses in
!> proportion). It needs LAMBDA_H > 0.
!>
!> Angles are given in degrees at the boundary and converted to radians here, once.
module hmod_props
  use hm_kinds, only: wp, deg, finite
  use hm_status, only: HM_OK, HM_ERR_BAD_PARAMETER
  use hm_checks, only: PROP_NAME_LEN, PROP_UNIT_LEN, PROP_DESC_LEN, RANGE_LEN, DE_MAX_DEFAULT, &
                       LAMBDA_MAX, check_model_props, de_max_ok, substeps_ok, de_sub_range, &
                       de_max_range, prop, first_nonfinite, table_row
  implicit none
  private

  integer, parameter, public :: HMOD_ID = 1   !! model id of the H-microdirectional model (2D)

  integer, parameter, public :: HP_MODEL = 1, HP_KN = 2, HP_KT = 3, HP_PHI_G = 4, HP_ALPHA0 = 5, &
                                HP_RG = 6, HP_NDIR = 7, HP_P0 = 8, HP_DE_SUB = 9, HP_DE_MAX = 10, &
                                HP_LAMBDA_H = 11, HP_ALPHA_BIRTH = 12, HP_RENEW_RULE = 13
  integer, parameter, public :: HMOD_NPROPS = 13    !! PROPS entries the H-model reads
  !> bits of RENEW_RULE: births from the packing's void ratio; losses from the open hexagons first
  integer, parameter, public :: RENEW_PACKING = 1, RENEW_LOSS_OPEN = 2
  !> bit of RENEW_RULE: the births carry the mean stress (hmod_physics:loaded_birth)
  integer, parameter, public :: RENEW_LOADED = 4
  !> PROPS entries the H-model needs: the renewal entries 11-13 may be left out (LAMBDA_H = 0)
  integer, parameter, public :: HMOD_NPROPS_MIN = 10
  !> cohorts of hexagons per direction when renewal is on [choice: the initial population,
  !> the renewed hexagons that carry force, those that have opened (hmod_physics:merge_listed);
  !> the renewed cohorts are empty in dilative directions, so a call costs about 1.8 to 2.6
  !> times the paper model's, docs/critical_state.md#cost]
  integer, parameter, public :: NCOH_RENEW = 3
  integer, parameter, public :: NDIR_MAX = 720       !! largest direction count accepted

  real(wp), parameter, public :: HMOD_DE_SUB_DEFAULT = 1.0e-2_wp  !! default largest sub-increment
  character(len=PROP_NAME_LEN), parameter :: hm_names(HMOD_NPROPS) = [character(len=PROP_NAME_LEN) :: &
       'MODEL', 'KN', 'KT', 'PHI_G', 'ALPHA0', 'RG', 'NDIR', 'P0', 'DE_SUB', 'DE_MAX', &
       'LAMBDA_H', 'ALPHA_BIRTH', 'RENEW_RULE']
  character(len=PROP_UNIT_LEN), parameter :: hm_units(HMOD_NPROPS) = [character(len=PROP_UNIT_LEN) :: &
       '-', 'force/length', 'force/length', 'deg', 'deg', 'length', '-', 'stress', '-', '-', '-', 'deg', '-']
  character(len=PROP_DESC_LEN), parameter :: hm_descs(HMOD_NPROPS) = [character(len=PROP_DESC_LEN) :: &
       'model id: 1 = H-microdirectional (2D, plane strain)', &
       'normal contact stiffness k_n (Eqs 17-18), > 0', &
       'tangential contact stiffness k_t (Eq. 19), > 0', &
       'contact friction angle phi_g (Eq. 19), in (0, 90)', &
       'initial opening angle alpha_0 (Eq. 24), in (0, 90)', &
       'grain radius r_g: free contact length 2 r_g, layer thickness 2 r_g, > 0', &
       'number of hexagon directions over [0, pi), 4 to 720', &
       'initial isotropic pressure, compression positive (used if STRESS = 0), >= 0', &
       'largest strain sub-increment, 0 selects the default 1e-2; at least DE_MAX/10000', &
       'largest accepted strain increment (larger: cutback): 0 (0.05) or 1e-6 to 1', &
       'renewal rate: d omega/omega = LAMBDA_H deps_nn; 0 (off, the paper model) to 1000', &
       'opening angle of new hexagons, in (0, 90); 0: from the load-bearing void ratio', &
       'renewal rule: 0; +1 packing void ratio; +2 open lost first; +4 (with 1) loaded']

  !> Validated parameters of the H-model, in the kernel's units (radians, friction coefficient).
  type, public :: hmod_params
    integer :: model = 0          !! model id
    real(wp) :: kn = 0.0_wp       !! normal contact stiffness (force/length)
    real(wp) :: kt = 0.0_wp       !! tangential contact stiffness (force/length)
    real(wp) :: mu = 0.0_wp       !! tan(phi_g)
    real(wp) :: alpha0 = 0.0_wp   !! initial opening angle (rad)
    real(wp) :: rg = 0.0_wp       !! grain radius (length)
    real(wp) :: d0 = 0.0_wp       !! free contact length 2 r_g (length)
    real(wp) :: h = 0.0_wp        !! out-of-plane thickness of a hexagon layer, 2 r_g (length)
    integer :: ndir = 0           !! number of directions
    real(wp) :: p0 = 0.0_wp       !! initial isotropic pressure (stress)
    real(wp) :: de_sub = 0.0_wp   !! largest sub-increment (-)
    real(wp) :: de_max = 0.0_wp   !! largest accepted increment (-)
    real(wp) :: lambda_h = 0.0_wp !! hexagon renewal rate (-), 0: off
    real(wp) :: alpha_birth = 0.0_wp !! opening angle of new hexagons (rad), 0: from the void ratio
    integer :: ncoh = 1           !! cohorts per direction: 1 (no renewal) or NCOH_RENEW
    integer :: renew_rule = 0     !! RENEW_RULE: sum of RENEW_PACKING, RENEW_LOSS_OPEN (0: neither)
  end type hmod_params

  public :: hmod_params_from_props, hmod_prop_info, hmod_prop_range

contains

  !> Name, unit and one-line description of PROPS(i) ('' when out of range).
  pure subroutine hmod_prop_info(i, name, unit, desc)
    integer, intent(in) :: i                              !! PROPS index
    character(len=PROP_NAME_LEN), intent(out) :: name     !! name, e.g. 'KN'
    character(len=PROP_UNIT_LEN), intent(out) :: unit     !! unit, e.g. 'force/length'
    character(len=PROP_DESC_LEN), intent(out) :: desc     !! meaning and range
    call table_row(i, hm_names, hm_units, hm_descs, name, unit, desc)
  end subroutine hmod_prop_info

  !> Read and validate PROPS. On failure `status` is set and `bad` names the offending index.
  pure subroutine hmod_params_from_props(props, par, status, bad)
    real(wp), intent(in) :: props(:)        !! PROPS as given by the host
    type(hmod_params), intent(out) :: par     !! validated parameters
    integer, intent(out) :: status          !! HM_OK or an HM_ERR_* code
    integer, intent(out) :: bad             !! offending PROPS index (0 if none)
    real(wp) :: x, lam, ab, rr

    call check_model_props(props, HMOD_ID, HMOD_NPROPS_MIN, status, bad)
    if (status /= HM_OK) return
    bad = first_nonfinite(props, HMOD_NPROPS_MIN + 1, HMOD_NPROPS)
    if (bad /= 0) then
      status = HM_ERR_BAD_PARAMETER
      return
    end if
    lam = 0.0_wp
    ab = 0.0_wp
    if (size(props) >= HP_LAMBDA_H) lam = props(HP_LAMBDA_H)
    if (size(props) >= HP_ALPHA_BIRTH) ab = props(HP_ALPHA_BIRTH)
    rr = 0.0_wp
    if (size(props) >= HP_RENEW_RULE) rr = props(HP_RENEW_RULE)

    status = HM_ERR_BAD_PARAMETER
    par%model = HMOD_ID
    bad = HP_KN;     if (.not. props(HP_KN) > 0.0_wp) return
    bad = HP_KT;     if (.not. props(HP_KT) > 0.0_wp) return
    bad = HP_PHI_G;  if (.not. (props(HP_PHI_G) > 0.0_wp .and. props(HP_PHI_G) < 90.0_wp)) return
    bad = HP_ALPHA0; if (.not. (props(HP_ALPHA0) > 0.0_wp .and. props(HP_ALPHA0) < 90.0_wp)) return
    bad = HP_RG;     if (.not. props(HP_RG) > 0.0_wp) return
    x = props(HP_NDIR)
    bad = HP_NDIR
    if (x < 4.0_wp .or. x > real(NDIR_MAX, wp)) return
    if (x /= real(nint(x), wp)) return
    bad = HP_P0;     if (props(HP_P0) < 0.0_wp) return
    bad = HP_DE_MAX; if (.not. de_max_ok(props(HP_DE_MAX))) return
    bad = HP_DE_SUB
    if (.not. substeps_ok(props(HP_DE_SUB), HMOD_DE_SUB_DEFAULT, props(HP_DE_MAX))) return
    bad = HP_LAMBDA_H;    if (.not. (lam >= 0.0_wp .and. lam <= LAMBDA_MAX)) return
    bad = HP_ALPHA_BIRTH; if (.not. (ab >= 0.0_wp .and. ab < 90.0_wp)) return
    bad = HP_RENEW_RULE
    if (.not. (rr == 0.0_wp .or. rr == 1.0_wp .or. rr == 2.0_wp .or. rr == 3.0_wp .or. &
               rr == 5.0_wp .or. rr == 7.0_wp)) return
    if (rr /= 0.0_wp .and. lam == 0.0_wp) return
    if (iand(nint(rr), RENEW_PACKING) /= 0 .and. ab /= 0.0_wp) return
    bad = 0
    status = HM_OK

    par%lambda_h = lam
    par%alpha_birth = ab*deg
    par%ncoh = 1
    if (lam > 0.0_wp) par%ncoh = NCOH_RENEW
    par%renew_rule = nint(rr)
    par%kn = props(HP_KN)
    par%kt = props(HP_KT)
    par%mu = tan(props(HP_PHI_G)*deg)
    par%alpha0 = props(HP_ALPHA0)*deg
    par%rg = props(HP_RG)
    par%d0 = 2.0_wp*par%rg
    par%h = 2.0_wp*par%rg
    par%ndir = nint(x)
    par%p0 = props(HP_P0)
    par%de_sub = props(HP_DE_SUB)
    if (par%de_sub == 0.0_wp) par%de_sub = HMOD_DE_SUB_DEFAULT
    par%de_max = props(HP_DE_MAX)
    if (par%de_max == 0.0_wp) par%de_max = DE_MAX_DEFAULT
  end subroutine hmod_params_from_props

  !> The range that works for PROPS(i).
  function hmod_prop_range(i, props) result(txt)
    integer, intent(in) :: i           !! PROPS index
    real(wp), intent(in) :: props(:)   !! PROPS (DE_SUB's bound depends on DE_MAX)
    character(len=RANGE_LEN) :: txt
    select case (i)
    case (HP_KN, HP_KT, HP_RG)
      txt = 'must be finite and > 0'
    case (HP_PHI_G, HP_ALPHA0)
      txt = 'must be in (0, 90) deg'
    case (HP_NDIR)
      txt = 'must be a whole number from 4 to 720'
    case (HP_DE_SUB)
      txt = de_sub_range(prop(props, HP_DE_MAX))
    case (HP_DE_MAX)
      txt = de_max_range()
    case (HP_P0)
      txt = 'must be finite and >= 0'
    case (HP_LAMBDA_H)
      txt = 'must be in [0, 1000] (0: no hexagon renewal, the paper model)'
    case (HP_ALPHA_BIRTH)
      txt = 'must be 0 (births from the void ratio of the hexagons carrying force) or in (0, 90) deg'
    case (HP_RENEW_RULE)
      txt = 'must be 0, 1, 2, 3, 5 or 7 (1, 3, 5, 7 need ALPHA_BIRTH = 0; all but 0 need LAMBDA_H > 0)'
    case default
      txt = 'must be finite'
    end select
  end function hmod_prop_range

end module hmod_props
