!> PROPS layout of every model: the only place that knows PROPS index numbers.
!>
!> H-microdirectional model (MODEL = 1), 2D, plane strain. Any consistent unit system:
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
!>
!> PROPS 11 and 12 are optional [choice: decks written for the paper model keep working]: a
!> PROPS of 10 entries reads as LAMBDA_H = 0 (no renewal, docs/critical_state.md).
!>
!> Microdirectional model (MODEL = 2), 3D (paper section 2, docs/microdir.md). Any consistent
!> unit system:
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
module hm_props
  use hm_kinds, only: wp, deg, finite
  use hm_status, only: HM_OK, HM_ERR_NPROPS, HM_ERR_BAD_MODEL, HM_ERR_BAD_PARAMETER
  use hm_sphere, only: sphere_rule_index
  use hm_substep, only: MAX_SUB, SUB_SLACK
  implicit none
  private

  integer, parameter, public :: HM_MODEL_HMICRO = 1   !! H-microdirectional model (2D)
  integer, parameter, public :: HM_MODEL_MICRODIR = 2 !! microdirectional model (3D)

  integer, parameter, public :: IP_MODEL = 1, IP_KN = 2, IP_KT = 3, IP_PHI_G = 4, IP_ALPHA0 = 5, &
                                IP_RG = 6, IP_NDIR = 7, IP_P0 = 8, IP_DE_SUB = 9, IP_DE_MAX = 10, &
                                IP_LAMBDA_H = 11, IP_ALPHA_BIRTH = 12
  integer, parameter, public :: NPROPS_HMICRO = 12    !! PROPS entries the H-model reads
  !> PROPS entries the H-model needs: the renewal entries 11, 12 may be left out (LAMBDA_H = 0)
  integer, parameter, public :: NPROPS_HMICRO_MIN = 10
  !> cohorts of hexagons per direction when renewal is on [choice: the initial population,
  !> the renewed hexagons that carry force, those that have opened (hmod_physics:merge_birth);
  !> the renewed cohorts are empty in dilative directions, so a call costs about twice the
  !> paper model's, docs/critical_state.md#cohorts]
  integer, parameter, public :: NCOH_RENEW = 3
  integer, parameter, public :: NDIR_MAX = 720       !! largest direction count accepted

  real(wp), parameter, public :: DE_SUB_DEFAULT = 1.0e-2_wp  !! default largest sub-increment
  real(wp), parameter, public :: DE_SUB_MIN = 1.0e-7_wp      !! smallest DE_SUB accepted (not 0)
  real(wp), parameter, public :: DE_MAX_DEFAULT = 5.0e-2_wp  !! default largest accepted increment
  !> DE_MAX accepted (when not 0): smaller would make every host increment a cutback, larger
  !> is not a small-strain increment
  real(wp), parameter, public :: DE_MAX_MIN = 1.0e-6_wp, DE_MAX_MAX = 1.0_wp

  integer, parameter, public :: PROP_NAME_LEN = 12, PROP_UNIT_LEN = 16, PROP_DESC_LEN = 80

  ! Microdirectional model (MODEL = 2)
  integer, parameter, public :: JP_MODEL = 1, JP_KN = 2, JP_KT = 3, JP_PHI_G = 4, JP_THETA_E = 5, &
                                JP_DENS = 6, JP_LAMBDA = 7, JP_NDIR = 8, JP_P0 = 9, JP_DE_SUB = 10, &
                                JP_DE_MAX = 11
  integer, parameter, public :: NPROPS_MICRODIR = 11  !! PROPS entries the microdirectional model reads
  real(wp), parameter, public :: LAMBDA_MAX = 1000.0_wp  !! largest fabric rate accepted
  !> default largest sub-increment of the microdirectional model (its own: the sub-increment
  !> error is first order, about 1e-4 of the stress at 1e-4, docs/microdir.md)
  real(wp), parameter, public :: MD_DE_SUB_DEFAULT = 1.0e-4_wp

  character(len=PROP_NAME_LEN), parameter :: md_names(NPROPS_MICRODIR) = &
       [character(len=PROP_NAME_LEN) :: 'MODEL', 'KN', 'KT', 'PHI_G', 'THETA_E', 'DENS', 'LAMBDA', &
        'NDIR', 'P0', 'DE_SUB', 'DE_MAX']
  character(len=PROP_UNIT_LEN), parameter :: md_units(NPROPS_MICRODIR) = &
       [character(len=PROP_UNIT_LEN) :: '-', 'force/length', 'force/length', 'deg', 'deg', &
        '1/length', '-', '-', 'stress', '-', '-']
  character(len=PROP_DESC_LEN), parameter :: md_descs(NPROPS_MICRODIR) = [character(len=PROP_DESC_LEN) :: &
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

  character(len=PROP_NAME_LEN), parameter :: hm_names(NPROPS_HMICRO) = [character(len=PROP_NAME_LEN) :: &
       'MODEL', 'KN', 'KT', 'PHI_G', 'ALPHA0', 'RG', 'NDIR', 'P0', 'DE_SUB', 'DE_MAX', &
       'LAMBDA_H', 'ALPHA_BIRTH']
  character(len=PROP_UNIT_LEN), parameter :: hm_units(NPROPS_HMICRO) = [character(len=PROP_UNIT_LEN) :: &
       '-', 'force/length', 'force/length', 'deg', 'deg', 'length', '-', 'stress', '-', '-', '-', 'deg']
  character(len=PROP_DESC_LEN), parameter :: hm_descs(NPROPS_HMICRO) = [character(len=PROP_DESC_LEN) :: &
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
       'opening angle of new hexagons, in (0, 90); 0: from the load-bearing void ratio']

  !> Validated parameters of the H-model, in the kernel's units (radians, friction coefficient).
  type, public :: hm_params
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
  end type hm_params

  !> Validated parameters of the microdirectional model, in the kernel's units.
  type, public :: md_params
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
  end type md_params

  public :: params_from_props, prop_name, prop_unit, prop_desc, nprops_of_model
  public :: model_of_props, md_params_from_props, de_sub_min_for, nprops_fixed_host

contains

  !> Number of PROPS a model reads (0 for an unknown model id).
  pure integer function nprops_of_model(model)
    integer, intent(in) :: model  !! model id
    select case (model)
    case (HM_MODEL_HMICRO)
      nprops_of_model = NPROPS_HMICRO
    case (HM_MODEL_MICRODIR)
      nprops_of_model = NPROPS_MICRODIR
    case default
      nprops_of_model = 0
    end select
  end function nprops_of_model

  !> Number of PROPS a host with a fixed parameter table (PLAXIS UDSM GetParamCount) passes:
  !> the H-model's 10 without the optional renewal entries [choice: existing PLAXIS and Kratos
  !> UDSM projects keep their parameter table; the renewal is reached through the UMAT and C
  !> interfaces, docs/critical_state.md], the microdirectional model's 11; 0 for an unknown id.
  pure integer function nprops_fixed_host(model)
    integer, intent(in) :: model  !! model id
    nprops_fixed_host = nprops_of_model(model)
    if (model == HM_MODEL_HMICRO) nprops_fixed_host = NPROPS_HMICRO_MIN
  end function nprops_fixed_host

  !> Name of PROPS(i) for a model ('' when out of range).
  pure function prop_name(model, i) result(name)
    integer, intent(in) :: model  !! model id
    integer, intent(in) :: i      !! PROPS index
    character(len=PROP_NAME_LEN) :: name
    name = ''
    if (model == HM_MODEL_HMICRO .and. i >= 1 .and. i <= NPROPS_HMICRO) name = hm_names(i)
    if (model == HM_MODEL_MICRODIR .and. i >= 1 .and. i <= NPROPS_MICRODIR) name = md_names(i)
  end function prop_name

  !> Unit of PROPS(i) for a model.
  pure function prop_unit(model, i) result(unit)
    integer, intent(in) :: model  !! model id
    integer, intent(in) :: i      !! PROPS index
    character(len=PROP_UNIT_LEN) :: unit
    unit = ''
    if (model == HM_MODEL_HMICRO .and. i >= 1 .and. i <= NPROPS_HMICRO) unit = hm_units(i)
    if (model == HM_MODEL_MICRODIR .and. i >= 1 .and. i <= NPROPS_MICRODIR) unit = md_units(i)
  end function prop_unit

  !> One-line description of PROPS(i) for a model.
  pure function prop_desc(model, i) result(desc)
    integer, intent(in) :: model  !! model id
    integer, intent(in) :: i      !! PROPS index
    character(len=PROP_DESC_LEN) :: desc
    desc = ''
    if (model == HM_MODEL_HMICRO .and. i >= 1 .and. i <= NPROPS_HMICRO) desc = hm_descs(i)
    if (model == HM_MODEL_MICRODIR .and. i >= 1 .and. i <= NPROPS_MICRODIR) desc = md_descs(i)
  end function prop_desc

  !> Read and validate PROPS. On failure `status` is set and `bad` names the offending index.
  pure subroutine params_from_props(props, par, status, bad)
    real(wp), intent(in) :: props(:)        !! PROPS as given by the host
    type(hm_params), intent(out) :: par     !! validated parameters
    integer, intent(out) :: status          !! HM_OK or an HM_ERR_* code
    integer, intent(out) :: bad             !! offending PROPS index (0 if none)
    real(wp) :: x, lam, ab
    integer :: i

    call check_model_props(props, HM_MODEL_HMICRO, NPROPS_HMICRO_MIN, status, bad)
    if (status /= HM_OK) return
    do i = NPROPS_HMICRO_MIN + 1, min(size(props), NPROPS_HMICRO)
      if (.not. finite(props(i))) then
        status = HM_ERR_BAD_PARAMETER
        bad = i
        return
      end if
    end do
    lam = 0.0_wp
    ab = 0.0_wp
    if (size(props) >= IP_LAMBDA_H) lam = props(IP_LAMBDA_H)
    if (size(props) >= IP_ALPHA_BIRTH) ab = props(IP_ALPHA_BIRTH)

    status = HM_ERR_BAD_PARAMETER
    par%model = HM_MODEL_HMICRO
    bad = IP_KN;     if (.not. props(IP_KN) > 0.0_wp) return
    bad = IP_KT;     if (.not. props(IP_KT) > 0.0_wp) return
    bad = IP_PHI_G;  if (.not. (props(IP_PHI_G) > 0.0_wp .and. props(IP_PHI_G) < 90.0_wp)) return
    bad = IP_ALPHA0; if (.not. (props(IP_ALPHA0) > 0.0_wp .and. props(IP_ALPHA0) < 90.0_wp)) return
    bad = IP_RG;     if (.not. props(IP_RG) > 0.0_wp) return
    x = props(IP_NDIR)
    bad = IP_NDIR
    if (x < 4.0_wp .or. x > real(NDIR_MAX, wp)) return
    if (x /= real(nint(x), wp)) return
    bad = IP_P0;     if (props(IP_P0) < 0.0_wp) return
    bad = IP_DE_MAX; if (.not. de_max_ok(props(IP_DE_MAX))) return
    bad = IP_DE_SUB
    if (.not. substeps_ok(props(IP_DE_SUB), DE_SUB_DEFAULT, props(IP_DE_MAX))) return
    bad = IP_LAMBDA_H;    if (.not. (lam >= 0.0_wp .and. lam <= LAMBDA_MAX)) return
    bad = IP_ALPHA_BIRTH; if (.not. (ab >= 0.0_wp .and. ab < 90.0_wp)) return
    bad = 0
    status = HM_OK

    par%lambda_h = lam
    par%alpha_birth = ab*deg
    par%ncoh = 1
    if (lam > 0.0_wp) par%ncoh = NCOH_RENEW
    par%kn = props(IP_KN)
    par%kt = props(IP_KT)
    par%mu = tan(props(IP_PHI_G)*deg)
    par%alpha0 = props(IP_ALPHA0)*deg
    par%rg = props(IP_RG)
    par%d0 = 2.0_wp*par%rg
    par%h = 2.0_wp*par%rg
    par%ndir = nint(x)
    par%p0 = props(IP_P0)
    par%de_sub = props(IP_DE_SUB)
    if (par%de_sub == 0.0_wp) par%de_sub = DE_SUB_DEFAULT
    par%de_max = props(IP_DE_MAX)
    if (par%de_max == 0.0_wp) par%de_max = DE_MAX_DEFAULT
  end subroutine params_from_props

  !> Model id in PROPS(1): HM_MODEL_HMICRO or HM_MODEL_MICRODIR, else 0 with HM_ERR_BAD_MODEL
  !> (HM_ERR_NPROPS when PROPS is empty).
  pure subroutine model_of_props(props, model, status)
    real(wp), intent(in) :: props(:)   !! PROPS as given by the host
    integer, intent(out) :: model      !! model id (0 if unknown)
    integer, intent(out) :: status     !! HM_OK, HM_ERR_NPROPS or HM_ERR_BAD_MODEL
    model = 0
    if (size(props) < 1) then
      status = HM_ERR_NPROPS
      return
    end if
    status = HM_ERR_BAD_MODEL
    if (.not. finite(props(1))) return
    if (props(1) == real(HM_MODEL_HMICRO, wp)) model = HM_MODEL_HMICRO
    if (props(1) == real(HM_MODEL_MICRODIR, wp)) model = HM_MODEL_MICRODIR
    if (model /= 0) status = HM_OK
  end subroutine model_of_props

  !> The start of every PROPS validation: PROPS(1) names `model`, there are at least `n`
  !> entries and the first `n` are finite. On failure `status` is set, `bad` the index.
  pure subroutine check_model_props(props, model, n, status, bad)
    real(wp), intent(in) :: props(:)   !! PROPS as given by the host
    integer, intent(in) :: model       !! model id expected in PROPS(1)
    integer, intent(in) :: n           !! PROPS entries the model reads
    integer, intent(out) :: status     !! HM_OK or HM_ERR_NPROPS, _BAD_MODEL, _BAD_PARAMETER
    integer, intent(out) :: bad        !! offending PROPS index (0 if none)
    integer :: i, found
    bad = 0
    call model_of_props(props, found, status)
    if (status == HM_OK .and. found /= model) status = HM_ERR_BAD_MODEL
    if (status == HM_ERR_BAD_MODEL) bad = 1
    if (status /= HM_OK) return
    if (size(props) < n) then
      status = HM_ERR_NPROPS
      return
    end if
    do i = 1, n
      if (.not. finite(props(i))) then
        status = HM_ERR_BAD_PARAMETER
        bad = i
        return
      end if
    end do
  end subroutine check_model_props

  !> Read and validate the PROPS of the microdirectional model (MODEL = 2). On failure
  !> `status` is set and `bad` names the offending index.
  pure subroutine md_params_from_props(props, par, status, bad)
    real(wp), intent(in) :: props(:)        !! PROPS as given by the host
    type(md_params), intent(out) :: par     !! validated parameters
    integer, intent(out) :: status          !! HM_OK or an HM_ERR_* code
    integer, intent(out) :: bad             !! offending PROPS index (0 if none)
    real(wp) :: x

    call check_model_props(props, HM_MODEL_MICRODIR, NPROPS_MICRODIR, status, bad)
    if (status /= HM_OK) return

    status = HM_ERR_BAD_PARAMETER
    par%model = HM_MODEL_MICRODIR
    bad = JP_KN;      if (.not. props(JP_KN) > 0.0_wp) return
    bad = JP_KT;      if (.not. props(JP_KT) > 0.0_wp) return
    bad = JP_PHI_G;   if (.not. (props(JP_PHI_G) > 0.0_wp .and. props(JP_PHI_G) < 90.0_wp)) return
    bad = JP_THETA_E; if (.not. (props(JP_THETA_E) >= 0.0_wp .and. props(JP_THETA_E) < 90.0_wp)) return
    bad = JP_DENS;    if (.not. props(JP_DENS) > 0.0_wp) return
    bad = JP_LAMBDA;  if (.not. (props(JP_LAMBDA) >= 0.0_wp .and. props(JP_LAMBDA) <= LAMBDA_MAX)) return
    x = props(JP_NDIR)
    bad = JP_NDIR
    if (x < 1.0_wp .or. x > 1.0e6_wp) return
    if (x /= real(nint(x), wp)) return
    if (sphere_rule_index(nint(x)) == 0) return
    bad = JP_P0;      if (props(JP_P0) < 0.0_wp) return
    bad = JP_DE_MAX;  if (.not. de_max_ok(props(JP_DE_MAX))) return
    bad = JP_DE_SUB
    if (.not. substeps_ok(props(JP_DE_SUB), MD_DE_SUB_DEFAULT, props(JP_DE_MAX))) return
    bad = 0
    status = HM_OK

    par%kn = props(JP_KN)
    par%kt = props(JP_KT)
    par%mu = tan(props(JP_PHI_G)*deg)
    par%theta_e = props(JP_THETA_E)*deg
    par%dens = props(JP_DENS)
    par%en = par%kn*par%dens
    par%et = par%kt*par%dens
    par%lambda = props(JP_LAMBDA)
    par%ndir = nint(x)
    par%p0 = props(JP_P0)
    par%de_sub = props(JP_DE_SUB)
    if (par%de_sub == 0.0_wp) par%de_sub = MD_DE_SUB_DEFAULT
    par%de_max = props(JP_DE_MAX)
    if (par%de_max == 0.0_wp) par%de_max = DE_MAX_DEFAULT
  end subroutine md_params_from_props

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

end module hm_props
