!> PROPS layout of the microdirectional model (MODEL = 2), 3D (paper section 2,
!> docs/microdir.md): the only place that knows its PROPS index numbers. Any consistent unit
!> system:
!>
!> | index | name    | unit           | meaning                                              | range            |
!> |-------|---------|----------------|------------------------------------------------------|------------------|
!> | 1     | MODEL   | -              | model id: 2 = microdirectional (3D)                  | 2                |
!> | 2     | KN      | force/length   | normal contact stiffness k_n (Eq. 5a)                | > 0              |
!> | 3     | KT      | force/length   | tangential contact stiffness k_t (Eq. 5b)            | > 0              |
!> | 4     | PHI_G   | deg            | contact friction angle phi_g (Eq. 5b)                | (0, 90)          |
!> | 5     | THETA_E | deg            | half-angle of the extinction cone (0: no cone)       | [0, 90)          |
!> | 6     | DENS    | 1/length       | contact density factor (2 r_g)^2 N_v [choice]        | > 0              |
!> | 7     | LAMBDA  | -              | fabric rate: d omega/omega = LAMBDA deps_nn [choice] | [0, 1000]        |
!> | 8     | NDIR    | -              | half-sphere directions (a Lebedev rule, hm_sphere)   | 7, 13, ..., 295  |
!> | 9     | P0      | stress         | initial isotropic pressure (used if STRESS = 0)      | >= 0             |
!> | 10    | DE_SUB  | -              | largest strain sub-increment (0: default 1e-4)       | 0, >= DE_MAX/1e4 |
!> | 11    | DE_MAX  | -              | largest accepted strain increment (0: default 0.05)  | 0, [1e-6, 1]     |
!>
!> Angles are given in degrees at the boundary and converted to radians here, once.
module mdir_props
  use hm_kinds, only: wp, deg
  use hm_status, only: HM_OK, HM_ERR_BAD_PARAMETER
  use hm_sphere, only: sphere_rule_index
  use hm_checks, only: PROP_NAME_LEN, PROP_UNIT_LEN, PROP_DESC_LEN, RANGE_LEN, DE_MAX_DEFAULT, &
                       LAMBDA_MAX, check_model_props, de_max_ok, substeps_ok, de_sub_range, &
                       de_max_range, prop, table_row
  implicit none
  private

  integer, parameter, public :: MDIR_ID = 2   !! model id of the microdirectional model (3D)

  integer, parameter, public :: MDP_MODEL = 1, MDP_KN = 2, MDP_KT = 3, MDP_PHI_G = 4, MDP_THETA_E = 5, &
                                MDP_DENS = 6, MDP_LAMBDA = 7, MDP_NDIR = 8, MDP_P0 = 9, MDP_DE_SUB = 10, &
                                MDP_DE_MAX = 11
  integer, parameter, public :: MDIR_NPROPS = 11  !! PROPS entries the microdirectional model reads
  !> default largest sub-increment of the microdirectional model (its own: the sub-increment
  !> error is first order, about 1e-4 of the stress at 1e-4, docs/microdir.md)
  real(wp), parameter, public :: MDIR_DE_SUB_DEFAULT = 1.0e-4_wp

  character(len=PROP_NAME_LEN), parameter :: md_names(MDIR_NPROPS) = &
       [character(len=PROP_NAME_LEN) :: 'MODEL', 'KN', 'KT', 'PHI_G', 'THETA_E', 'DENS', 'LAMBDA', &
        'NDIR', 'P0', 'DE_SUB', 'DE_MAX']
  character(len=PROP_UNIT_LEN), parameter :: md_units(MDIR_NPROPS) = &
       [character(len=PROP_UNIT_LEN) :: '-', 'force/length', 'force/length', 'deg', 'deg', &
        '1/length', '-', '-', 'stress', '-', '-']
  character(len=PROP_DESC_LEN), parameter :: md_descs(MDIR_NPROPS) = [character(len=PROP_DESC_LEN) :: &
       'model id: 2 = microdirectional (3D, extinction cone)', &
       'normal contact stiffness k_n (Eq. 5a), > 0', &
       'tangential contact stiffness k_t (Eq. 5b), > 0', &
       'contact friction angle phi_g (Eq. 5b), in (0, 90)', &
       'half-angle theta_e of the extinction cone, in [0, 90); 0 switches the cone off', &
       'contact density factor (2 r_g)^2 N_v: stress scale kn*DENS, > 0', &
       'fabric rate lambda: d omega/omega = lambda deps_nn, 0 (off) to 1000', &
       'half-sphere directions: 7 13 19 25 43 55 73 85 97 151 175 217 295', &
       'initial isotropic pressure, compression positive (used if STRESS = 0), >= 0', &
       'largest strain sub-increment, 0 selects the default 1e-4; at least DE_MAX/10000', &
       'largest accepted strain increment (larger: cutback): 0 (0.05) or 1e-6 to 1']

  !> Validated parameters of the microdirectional model, in the kernel's units.
  type, public :: mdir_params
    integer :: model = 0          !! model id
    real(wp) :: kn = 0.0_wp       !! normal contact stiffness (force/length)
    real(wp) :: kt = 0.0_wp       !! tangential contact stiffness (force/length)
    real(wp) :: mu = 0.0_wp       !! tan(phi_g)
    real(wp) :: theta_e = 0.0_wp  !! half-angle of the extinction cone (rad), 0: no cone
    real(wp) :: dens = 0.0_wp     !! contact density factor (2 r_g)^2 N_v (1/length)
    real(wp) :: en = 0.0_wp       !! scaled normal stiffness kn*dens (stress)
    real(wp) :: et = 0.0_wp       !! scaled tangential stiffness kt*dens (stress)
    real(wp) :: lambda = 0.0_wp   !! fabric rate (-)
    integer :: ndir = 0           !! number of half-sphere directions
    real(wp) :: p0 = 0.0_wp       !! initial isotropic pressure (stress)
    real(wp) :: de_sub = 0.0_wp   !! largest sub-increment (-)
    real(wp) :: de_max = 0.0_wp   !! largest accepted increment (-)
  end type mdir_params

  public :: mdir_params_from_props, mdir_prop_info, mdir_prop_range

contains

  !> Name, unit and one-line description of PROPS(i) ('' when out of range).
  pure subroutine mdir_prop_info(i, name, unit, desc)
    integer, intent(in) :: i                              !! PROPS index
    character(len=PROP_NAME_LEN), intent(out) :: name     !! name, e.g. 'KN'
    character(len=PROP_UNIT_LEN), intent(out) :: unit     !! unit, e.g. 'force/length'
    character(len=PROP_DESC_LEN), intent(out) :: desc     !! meaning and range
    call table_row(i, md_names, md_units, md_descs, name, unit, desc)
  end subroutine mdir_prop_info

  !> Read and validate the PROPS of the microdirectional model (MODEL = 2). On failure
  !> `status` is set and `bad` names the offending index.
  pure subroutine mdir_params_from_props(props, par, status, bad)
    real(wp), intent(in) :: props(:)        !! PROPS as given by the host
    type(mdir_params), intent(out) :: par     !! validated parameters
    integer, intent(out) :: status          !! HM_OK or an HM_ERR_* code
    integer, intent(out) :: bad             !! offending PROPS index (0 if none)
    real(wp) :: x

    call check_model_props(props, MDIR_ID, MDIR_NPROPS, status, bad)
    if (status /= HM_OK) return

    status = HM_ERR_BAD_PARAMETER
    par%model = MDIR_ID
    bad = MDP_KN;      if (.not. props(MDP_KN) > 0.0_wp) return
    bad = MDP_KT;      if (.not. props(MDP_KT) > 0.0_wp) return
    bad = MDP_PHI_G;   if (.not. (props(MDP_PHI_G) > 0.0_wp .and. props(MDP_PHI_G) < 90.0_wp)) return
    bad = MDP_THETA_E; if (.not. (props(MDP_THETA_E) >= 0.0_wp .and. props(MDP_THETA_E) < 90.0_wp)) return
    bad = MDP_DENS;    if (.not. props(MDP_DENS) > 0.0_wp) return
    bad = MDP_LAMBDA;  if (.not. (props(MDP_LAMBDA) >= 0.0_wp .and. props(MDP_LAMBDA) <= LAMBDA_MAX)) return
    x = props(MDP_NDIR)
    bad = MDP_NDIR
    if (x < 1.0_wp .or. x > 1.0e6_wp) return
    if (x /= real(nint(x), wp)) return
    if (sphere_rule_index(nint(x)) == 0) return
    bad = MDP_P0;      if (props(MDP_P0) < 0.0_wp) return
    bad = MDP_DE_MAX;  if (.not. de_max_ok(props(MDP_DE_MAX))) return
    bad = MDP_DE_SUB
    if (.not. substeps_ok(props(MDP_DE_SUB), MDIR_DE_SUB_DEFAULT, props(MDP_DE_MAX))) return
    bad = 0
    status = HM_OK

    par%kn = props(MDP_KN)
    par%kt = props(MDP_KT)
    par%mu = tan(props(MDP_PHI_G)*deg)
    par%theta_e = props(MDP_THETA_E)*deg
    par%dens = props(MDP_DENS)
    par%en = par%kn*par%dens
    par%et = par%kt*par%dens
    par%lambda = props(MDP_LAMBDA)
    par%ndir = nint(x)
    par%p0 = props(MDP_P0)
    par%de_sub = props(MDP_DE_SUB)
    if (par%de_sub == 0.0_wp) par%de_sub = MDIR_DE_SUB_DEFAULT
    par%de_max = props(MDP_DE_MAX)
    if (par%de_max == 0.0_wp) par%de_max = DE_MAX_DEFAULT
  end subroutine mdir_params_from_props

  !> The range that works for PROPS(i).
  function mdir_prop_range(i, props) result(txt)
    integer, intent(in) :: i           !! PROPS index
    real(wp), intent(in) :: props(:)   !! PROPS (DE_SUB's bound depends on DE_MAX)
    character(len=RANGE_LEN) :: txt
    select case (i)
    case (MDP_KN, MDP_KT, MDP_DENS)
      txt = 'must be finite and > 0'
    case (MDP_PHI_G)
      txt = 'must be in (0, 90) deg'
    case (MDP_THETA_E)
      txt = 'must be in [0, 90) deg (0: no extinction cone)'
    case (MDP_LAMBDA)
      txt = 'must be in [0, 1000]'
    case (MDP_NDIR)
      txt = 'must be one of 7 13 19 25 43 55 73 85 97 151 175 217 295'
    case (MDP_DE_SUB)
      txt = de_sub_range(prop(props, MDP_DE_MAX))
    case (MDP_DE_MAX)
      txt = de_max_range()
    case (MDP_P0)
      txt = 'must be finite and >= 0'
    case default
      txt = 'must be finite'
    end select
  end function mdir_prop_range

end module mdir_props
