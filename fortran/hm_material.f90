!> The one material entry every boundary calls (UMAT, C interface, f2py): validation, first-call
!> initialisation, dispatch on the model id in PROPS(1), and the status messages.
!> Internal convention: compression positive, 3D Voigt (11, 22, 33, 12, 13, 23), engineering
!> shear. The sign change to the FE convention happens in hm_umat only.
module hm_material
  use hm_kinds, only: wp, deg, finite
  use hm_status
  use hm_props, only: hm_params, params_from_props, prop_name, nprops_of_model, HM_MODEL_HMICRO, &
                      NPROPS_HMICRO, NPROPS_HMICRO_MIN, IP_NDIR, PROP_NAME_LEN, md_params, md_params_from_props, &
                      model_of_props, HM_MODEL_MICRODIR, NPROPS_MICRODIR, JP_NDIR, JP_THETA_E, &
                      IP_DE_SUB, IP_DE_MAX, JP_DE_SUB, JP_DE_MAX, de_sub_min_for, DE_MAX_MIN, &
                      DE_MAX_MAX, IP_KN, IP_KT, IP_RG, IP_LAMBDA_H, IP_ALPHA_BIRTH, JP_KN, JP_KT, JP_DENS
  use hm_state, only: IS_INIT, IS_MODEL, IS_NDIR, nstatv_hmicro, nstatv_microdir, &
                      hmodel_state_ok, microdir_state_ok, state_name, md_state_name
  use hm_hmodel, only: hmodel_init, hmodel_update, hmodel_substeps, isotropic_ratio, &
                       strain_emax_2d
  use hm_microdir, only: microdir_init, microdir_update, microdir_substeps, strain_emax
  use hm_substep, only: MAX_SUB
  implicit none
  private

  integer, parameter, public :: HM_MSG_LEN = 480
  !> Out-of-plane strain increments (33, 13, 23) are accepted by the 2D model up to this
  !> fraction of the in-plane increment (round-off of hosts that expand plane strain to 3D).
  real(wp), parameter, public :: OOP_TOL = 1.0e-8_wp
  !> Largest dimensionless contact stiffness kn/(2 rg p) of the H-model at its initial mean
  !> pressure p. Normal forces are kn times overlaps taken from branch lengths of order 2 rg, so
  !> their relative round-off is about eps kn/(2 rg p) (2.2e-6 at this bound): beyond it the
  !> overlaps cannot be represented in double precision and the stress would be wrong without
  !> notice (at 1e17 it is 6 % off, at 1e20 every force is zero).
  real(wp), parameter, public :: KAPPA_MAX = 1.0e10_wp

  public :: material_update, material_nstatv, material_message, admissible_alpha0_range

contains

  !> State variables needed by the model and parameters in PROPS (0 with status if invalid).
  pure subroutine material_nstatv(props, nstatv, status, info)
    real(wp), intent(in) :: props(:)   !! PROPS
    integer, intent(out) :: nstatv     !! state variables needed
    integer, intent(out) :: status     !! HM_OK or a configuration error
    real(wp), intent(out) :: info(4)   !! details for the message
    type(hm_params) :: par
    type(md_params) :: mpar
    integer :: model
    nstatv = 0
    call model_of_props(props, model, status)
    if (model == HM_MODEL_MICRODIR) then
      call checked_md_params(props, mpar, status, info)
      if (status == HM_OK) nstatv = nstatv_microdir(mpar%ndir)
      return
    end if
    call checked_params(props, par, status, info)
    if (status == HM_OK) nstatv = nstatv_hmicro(par%ndir, par%ncoh)
  end subroutine material_nstatv

  pure subroutine checked_md_params(props, par, status, info)
    real(wp), intent(in) :: props(:)
    type(md_params), intent(out) :: par
    integer, intent(out) :: status
    real(wp), intent(out) :: info(4)
    integer :: bad
    call md_params_from_props(props, par, status, bad)
    info = params_info(props, status, bad, NPROPS_MICRODIR)
  end subroutine checked_md_params

  pure subroutine checked_params(props, par, status, info)
    real(wp), intent(in) :: props(:)
    type(hm_params), intent(out) :: par
    integer, intent(out) :: status
    real(wp), intent(out) :: info(4)
    integer :: bad
    call params_from_props(props, par, status, bad)
    info = params_info(props, status, bad, NPROPS_HMICRO_MIN)
  end subroutine checked_params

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
    else if (.not. all(finite(deps))) then
      status = HM_ERR_NONFINITE_STRAIN
    else if (emax > de_max) then
      status = HM_ERR_INCREMENT_TOO_LARGE
      info(1:2) = [emax, de_max]
    else if (statev(IS_INIT) == 0.0_wp) then
      first = .true.
    else if (statev(IS_INIT) /= 1.0_wp .or. statev(IS_MODEL) /= real(model, wp)) then
      status = HM_ERR_STATE
      info(1:3) = [1.0_wp, statev(IS_INIT), statev(IS_MODEL)]
    else if (statev(IS_NDIR) /= real(ndir, wp)) then
      status = HM_ERR_STATE
      info(1:3) = [2.0_wp, statev(IS_NDIR), real(ndir, wp)]
    end if
  end subroutine check_call

  !> Details for the message of a PROPS validation failure.
  pure function params_info(props, status, bad, nneeded) result(info)
    real(wp), intent(in) :: props(:)
    integer, intent(in) :: status, bad, nneeded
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
    end select
  end function params_info

  !> One material update, dispatched on the model id in PROPS(1). On the first call
  !> (STATEV(INIT) = 0) the state is built from `sig` (if it is not zero) or from the isotropic
  !> pressure P0 in PROPS, then the increment is applied. On any failure `sig` and `statev` are
  !> left as they were and `ddsdde` is zero.
  pure subroutine material_update(props, statev, sig, deps, ddsdde, nsub, status, info, sig_start)
    real(wp), intent(in) :: props(:)         !! PROPS (see hm_props)
    real(wp), intent(inout) :: statev(:)     !! STATEV (see hm_state)
    real(wp), intent(inout) :: sig(6)        !! stress, compression positive
    real(wp), intent(in) :: deps(6)          !! strain increment, compression positive
    real(wp), intent(out) :: ddsdde(6, 6)    !! consistent tangent d sig / d deps
    integer, intent(out) :: nsub             !! sub-increments used
    integer, intent(out) :: status           !! HM_OK or an HM_ERR_* code
    real(wp), intent(out) :: info(4)         !! details for the message
    real(wp), intent(out), optional :: sig_start(6)  !! stress at the start of the increment
                                             !! (the initial state on the first call)
    real(wp) :: s0(6)
    integer :: model
    call model_of_props(props, model, status)
    select case (model)
    case (HM_MODEL_MICRODIR)
      call update_microdir(props, statev, sig, deps, ddsdde, nsub, status, info, s0)
    case (HM_MODEL_HMICRO)
      call update_hmicro(props, statev, sig, deps, ddsdde, nsub, status, info, s0)
    case default
      ddsdde = 0.0_wp
      nsub = 0
      s0 = sig
      info = 0.0_wp
      if (size(props) >= 1) info(1) = props(1)
      if (status == HM_OK) status = HM_ERR_BAD_MODEL
    end select
    if (present(sig_start)) sig_start = s0
  end subroutine material_update

  !> The microdirectional model (MODEL = 2), 3D: all six components are used.
  pure subroutine update_microdir(props, statev, sig, deps, ddsdde, nsub, status, info, sig_start)
    real(wp), intent(in) :: props(:)         !! PROPS (see hm_props)
    real(wp), intent(inout) :: statev(:)     !! STATEV (see hm_state)
    real(wp), intent(inout) :: sig(6)        !! stress, compression positive
    real(wp), intent(in) :: deps(6)          !! strain increment, compression positive
    real(wp), intent(out) :: ddsdde(6, 6)    !! consistent tangent d sig / d deps
    integer, intent(out) :: nsub             !! sub-increments used
    integer, intent(out) :: status           !! HM_OK or an HM_ERR_* code
    real(wp), intent(out) :: info(4)         !! details for the message
    real(wp), intent(out) :: sig_start(6)    !! stress at the start of the increment
    type(md_params) :: par
    real(wp) :: sig0(6), sg(6), dd(6, 6), emax
    real(wp), allocatable :: st(:)
    integer :: need, bad, ierr
    logical :: first

    sig_start = sig
    ddsdde = 0.0_wp
    nsub = 0
    call checked_md_params(props, par, status, info)
    if (status /= HM_OK) return
    need = nstatv_microdir(par%ndir)
    emax = 0.0_wp
    if (all(finite(deps))) emax = strain_emax(deps)
    call check_call(statev, need, HM_MODEL_MICRODIR, par%ndir, deps, emax, par%de_max, first, &
                    status, info)
    if (status /= HM_OK) return
    if (.not. first) then
      bad = microdir_state_ok(statev, par%ndir, par%mu)
      if (bad /= 0) then
        status = HM_ERR_STATE
        info(1:3) = [3.0_wp, real(bad, wp), statev(bad)]
        return
      end if
    end if
    ! The update works on a copy of the state it needs (not of the whole STATEV: a host may pass
    ! more), on the heap: this model's per-direction work arrays are large (hm_microdir).
    allocate (st(need), stat=ierr)
    if (ierr /= 0) then
      status = HM_ERR_NO_CONVERGENCE
      info = [0.0_wp, 0.0_wp, 0.0_wp, 1.0_wp]
      return
    end if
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

    call microdir_update(par, deps, st, sg, dd, status, info)
    if (status /= HM_OK) return
    if (.not. (all(finite(sg)) .and. all(finite(dd)) .and. microdir_state_ok(st, par%ndir, par%mu) == 0)) then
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
  end subroutine update_microdir

  !> The H-microdirectional model (MODEL = 1), 2D plane strain.
  pure subroutine update_hmicro(props, statev, sig, deps, ddsdde, nsub, status, info, sig_start)
    real(wp), intent(in) :: props(:)         !! PROPS (see hm_props)
    real(wp), intent(inout) :: statev(:)     !! STATEV (see hm_state)
    real(wp), intent(inout) :: sig(6)        !! stress, compression positive
    real(wp), intent(in) :: deps(6)          !! strain increment, compression positive
    real(wp), intent(out) :: ddsdde(6, 6)    !! consistent tangent d sig / d deps
    integer, intent(out) :: nsub             !! sub-increments used
    integer, intent(out) :: status           !! HM_OK or an HM_ERR_* code
    real(wp), intent(out) :: info(4)         !! details for the message
    real(wp), intent(out) :: sig_start(6)    !! stress at the start of the increment
    type(hm_params) :: par
    real(wp) :: sig2(3), sig0(3), d2(3), dd2(3, 3), scale, emax, p, kappa
    integer :: need, i, bad
    logical :: first

    sig_start = sig
    ddsdde = 0.0_wp
    nsub = 0
    call checked_params(props, par, status, info)
    if (status /= HM_OK) return

    need = nstatv_hmicro(par%ndir, par%ncoh)
    d2 = deps([1, 2, 4])
    emax = 0.0_wp
    if (all(finite(deps))) then
      scale = maxval(abs(d2))
      if (size(statev) >= need .and. &
          max(abs(deps(3)), abs(deps(5)), abs(deps(6))) > OOP_TOL*scale + 1.0e-300_wp) then
        status = HM_ERR_OUT_OF_PLANE
        info(1:3) = deps([3, 5, 6])
        return
      end if
      emax = strain_emax_2d(d2)
    end if
    call check_call(statev, need, HM_MODEL_HMICRO, par%ndir, deps, emax, par%de_max, first, &
                    status, info)
    if (status /= HM_OK) return

    if (first) then
      if (.not. all(finite(sig))) then
        status = HM_ERR_INITIAL_STRESS
        info(1:3) = sig([1, 2, 4])
        return
      end if
      sig0 = sig([1, 2, 4])
      if (all(sig0 == 0.0_wp)) sig0 = [par%p0, par%p0, 0.0_wp]
      ! overlaps representable at the initial pressure (KAPPA_MAX)
      p = 0.5_wp*(sig0(1) + sig0(2))
      if (p > 0.0_wp) then
        kappa = par%kn/(p*par%d0)
        if (.not. kappa <= KAPPA_MAX) then
          status = HM_ERR_STIFFNESS_RANGE
          info = [kappa, KAPPA_MAX, p, par%d0]
          return
        end if
      end if
      call first_update(par, sig0, d2, statev(1:need), sig2, dd2, sig_start, status, info)
    else
      ! (d1, d2 >= 0.1 d0: an overlap of 90 % of the grain diameter is no state of the model)
      !<check-cost> without: bad = 0
      bad = hmodel_state_ok(statev, par%ndir, par%mu*par%kn*par%d0*(1.0_wp + 1.0e-9_wp), &
                            0.1_wp*par%d0, par%ncoh)
      !</check-cost>
      if (bad /= 0) then
        status = HM_ERR_STATE
        info(1:3) = [3.0_wp, real(bad, wp), statev(bad)]
        return
      end if
      ! hmodel_update writes statev only once the update is known to be finite
      call hmodel_update(par, d2, statev(1:need), sig2, dd2, status, info)
    end if
    if (status /= HM_OK) then
      sig_start = sig
      return
    end if
    nsub = hmodel_substeps(par, d2)

    ! Plane strain in a 3D host [choice]: sigma_33 = (sigma_11 + sigma_22)/2, the 2D mean
    ! stress; it does not feed back into the in-plane response. The out-of-plane diagonal of
    ! DDSDDE (33, 13, 23) gets the mean in-plane normal stiffness so that hosts which expand
    ! plane-strain elements to 3D see a regular matrix; those strains are required to be zero.
    sig = 0.0_wp
    sig([1, 2, 4]) = sig2
    sig(3) = 0.5_wp*(sig2(1) + sig2(2))
    ddsdde([1, 2, 4], [1, 2, 4]) = dd2
    ddsdde(3, [1, 2, 4]) = 0.5_wp*(dd2(1, :) + dd2(2, :))
    scale = max(0.5_wp*(dd2(1, 1) + dd2(2, 2)), tiny(1.0_wp))
    do i = 3, 6
      if (i /= 4) ddsdde(i, i) = scale
    end do
    status = HM_OK
  end subroutine update_hmicro

  !> First call of the H-model: build the state from sig0 in a copy (of the entries the model
  !> needs, NSTATV-independent), apply the first increment to it, and commit it only on success.
  pure subroutine first_update(par, sig0, d2, statev, sig2, dd2, sig_start, status, info)
    type(hm_params), intent(in) :: par     !! parameters
    real(wp), intent(in) :: sig0(3)        !! initial stress (11, 22, 12), compression > 0
    real(wp), intent(in) :: d2(3)          !! strain increment (11, 22, gamma12)
    real(wp), intent(inout) :: statev(:)   !! the model's STATEV entries, written on success
    real(wp), intent(out) :: sig2(3)       !! new stress (11, 22, 12)
    real(wp), intent(out) :: dd2(3, 3)     !! tangent
    real(wp), intent(inout) :: sig_start(6) !! stress of the initial state (set on success)
    integer, intent(out) :: status         !! HM_OK or an HM_ERR_* code
    real(wp), intent(out) :: info(4)       !! details for the message
    real(wp) :: st(size(statev)), s0(3)
    dd2 = 0.0_wp
    st = statev
    call hmodel_init(par, sig0, st, s0, status, info)
    sig2 = s0
    if (status /= HM_OK) return
    call hmodel_update(par, d2, st, sig2, dd2, status, info)
    if (status /= HM_OK) return
    sig_start = [s0(1), s0(2), 0.5_wp*(s0(1) + s0(2)), s0(3), 0.0_wp, 0.0_wp]
    statev = st
  end subroutine first_update

  !> Range of alpha_0 for which an isotropic state has admissible forces (|T1| <= tan(phi_g) N1):
  !> bisection on the closed form of hm_hmodel:isotropic_ratio. Returns amin > amax if empty.
  pure subroutine admissible_alpha0_range(mu, amin, amax)
    real(wp), intent(in) :: mu           !! tan(phi_g)
    real(wp), intent(out) :: amin, amax  !! admissible range of alpha_0 (rad)
    real(wp) :: a, b, m, astar
    integer :: it
    ! |ratio| vanishes at astar (about 53 deg), increases away from it on (0, 90) deg.
    a = 30.0_wp*deg
    b = 70.0_wp*deg
    do it = 1, 200
      m = 0.5_wp*(a + b)
      if (isotropic_ratio(m) < 0.0_wp) then
        a = m
      else
        b = m
      end if
    end do
    astar = 0.5_wp*(a + b)
    a = 1.0e-6_wp
    b = astar
    do it = 1, 200
      m = 0.5_wp*(a + b)
      if (abs(isotropic_ratio(m)) > mu) then
        a = m
      else
        b = m
      end if
    end do
    amin = b
    a = astar
    b = 90.0_wp*deg - 1.0e-9_wp
    do it = 1, 200
      m = 0.5_wp*(a + b)
      if (abs(isotropic_ratio(m)) > mu) then
        b = m
      else
        a = m
      end if
    end do
    amax = a
  end subroutine admissible_alpha0_range

  !> A message a user can act on, for a status code and its info values. Numbers are written
  !> with num() (never a fixed width, so never Fortran's overflow asterisks).
  function material_message(status, info, props) result(msg)
    integer, intent(in) :: status      !! HM_* code
    real(wp), intent(in) :: info(4)    !! details returned with it
    real(wp), intent(in) :: props(:)   !! PROPS of the call (for names and ranges)
    character(len=HM_MSG_LEN) :: msg
    real(wp) :: amin, amax
    integer :: model, mstat

    call model_of_props(props, model, mstat)
    if (model == HM_MODEL_MICRODIR) then
      msg = microdir_message(status, info, props)
      return
    end if
    select case (status)
    case (HM_ERR_NO_CONVERGENCE)
      if (info(1) >= 1.0_wp) then
        msg = 'the hexagon solve failed at direction '//num(info(1))//' (theta = '// &
              num(info(2), 5)//' deg): increment refused, stress and state unchanged; '// &
              'cut the time step back'
      else
        msg = 'the update gave a non-finite stress, tangent or state: increment refused, '// &
              'stress and state unchanged; cut the time step back'
      end if
    case (HM_ERR_NPROPS)
      msg = 'too few material constants: NPROPS = '//num(info(1))//', the H-microdirectional '// &
            'model (MODEL = 1) reads '//num(info(2))//' (MODEL, KN, KT, PHI_G, ALPHA0, RG, '// &
            'NDIR, P0, DE_SUB, DE_MAX)'
    case (HM_ERR_BAD_PARAMETER)
      msg = bad_parameter_message(HM_MODEL_HMICRO, info, props)
    case (HM_ERR_NSTATV)
      msg = 'too few state variables: NSTATV = '//num(info(1))//', the model needs '// &
            num(info(2))//' for NDIR = '//num(info(3))//' (7 + 5*NDIR); set *DEPVAR to at '// &
            'least that'
    case (HM_ERR_NTENS)
      msg = 'unsupported stress components: NTENS = '//num(info(1))//', NDI = '//num(info(2))// &
            ', NSHR = '//num(info(3))//'; the 2D model needs plane strain (NTENS = 4) or '// &
            '3D-expanded plane strain (NTENS = 6 with zero out-of-plane strain); plane stress '// &
            'is not supported'
    case (HM_ERR_INADMISSIBLE_INITIAL)
      if (info(4) < 0.0_wp) then
        msg = 'initial state not admissible: hexagon '//num(info(1))//' (theta = '// &
              num(info(2), 5)//' deg) would need a tensile side force, T1/N1 = '// &
              num(info(3), 5)//' > tan(ALPHA0) = '//num(-info(4), 5)//', and a hexagon '// &
              'cannot hold one (N1 sin(alpha) - T1 cos(alpha) >= 0; docs/hmodel.md, no '// &
              'tension): make the initial stress less anisotropic or ALPHA0 larger'
        return
      end if
      call admissible_alpha0_range(info(4), amin, amax)
      msg = 'initial state not admissible: hexagon '//num(info(1))//' (theta = '// &
            num(info(2), 5)//' deg) would need |T1|/N1 = '//num(info(3), 5)//' > tan(PHI_G) = '// &
            num(info(4), 5)//'. Under isotropic stress ALPHA0 must lie in ['//num(amin/deg, 4)// &
            ', '//num(amax/deg, 4)//'] deg for PHI_G = '//num(atan(info(4))/deg, 4)// &
            ' deg; an anisotropic initial stress narrows this range'
    case (HM_ERR_INITIAL_STRESS)
      if (info(4) < 0.0_wp) then
        msg = 'initial stress (11, 22, 12) = ('//num(-info(1))//', '//num(-info(2))//', '// &
              num(-info(3))//') (tension positive) cannot be carried: the contact overlaps it '// &
              'needs are not small against the grain size (forces of order kn rg); raise KN '// &
              'or RG, or lower the initial stress'
      else
        msg = 'initial stress not compressive: in-plane stress (11, 22, 12) = ('// &
              num(-info(1))//', '//num(-info(2))//', '//num(-info(3))//') (tension '// &
              'positive); give a compressive STRESS on the first call (*INITIAL CONDITIONS, '// &
              'TYPE=STRESS) or P0 > 0 in PROPS'
      end if
    case (HM_ERR_STIFFNESS_RANGE)
      msg = 'contact stiffness out of the representable range: kn/(2 rg p) = '// &
            num(info(1), 4)//' at the initial mean pressure p = '//num(info(3), 5)// &
            ' (KN = '//num(prop(props, IP_KN))//', RG = '//num(prop(props, IP_RG))// &
            '); the contact overlaps p/kn would be below '//num(1.0_wp/info(2), 2)// &
            ' of the grain size and the forces would lose their precision. kn/(2 rg p) '// &
            'must be at most '//num(info(2), 2)//': lower KN, or check the units of KN, RG '// &
            'and the stress (one system for all)'
    case (HM_ERR_OUT_OF_PLANE)
      msg = 'out-of-plane strain increments (33, 13, 23) = ('//num(-info(1))//', '// &
            num(-info(2))//', '//num(-info(3))//') are not zero: the H-microdirectional '// &
            'model is 2D (plane strain) and cannot be used with 3D elements'
    case (HM_ERR_STATE)
      msg = state_message(HM_MODEL_HMICRO, info, props)
    case default
      msg = material_message_common(status, info)
    end select
  end function material_message

  !> Messages of the microdirectional model (MODEL = 2) where they differ from the H-model's.
  function microdir_message(status, info, props) result(msg)
    integer, intent(in) :: status      !! HM_* code
    real(wp), intent(in) :: info(4)    !! details returned with it
    real(wp), intent(in) :: props(:)   !! PROPS of the call
    character(len=HM_MSG_LEN) :: msg
    select case (status)
    case (HM_ERR_NO_CONVERGENCE)
      if (info(4) == 1.0_wp) then
        msg = 'could not allocate the work arrays of the microdirectional update: increment '// &
              'refused, stress and state unchanged'
      else
        msg = 'the microdirectional update gave a non-finite stress, tangent or state: '// &
              'increment refused, stress and state unchanged; cut the time step back'
      end if
    case (HM_ERR_NPROPS)
      msg = 'too few material constants: NPROPS = '//num(info(1))//', the microdirectional '// &
            'model (MODEL = 2) reads '//num(info(2))//' (MODEL, KN, KT, PHI_G, THETA_E, DENS, '// &
            'LAMBDA, NDIR, P0, DE_SUB, DE_MAX)'
    case (HM_ERR_BAD_PARAMETER)
      msg = bad_parameter_message(HM_MODEL_MICRODIR, info, props)
    case (HM_ERR_NSTATV)
      msg = 'too few state variables: NSTATV = '//num(info(1))//', the microdirectional model '// &
            'needs '//num(info(2))//' for NDIR = '//num(info(3))//' (18 + 4*NDIR); set '// &
            '*DEPVAR to at least that'
    case (HM_ERR_NTENS)
      msg = 'unsupported stress components: NTENS = '//num(info(1))//', NDI = '//num(info(2))// &
            ', NSHR = '//num(info(3))//'; the 3D model needs NTENS = 6 (3D) or NTENS = 4 '// &
            '(plane strain, axisymmetric: 13 and 23 are zero by symmetry); plane stress is '// &
            'not supported'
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
      msg = state_message(HM_MODEL_MICRODIR, info, props)
    case default
      msg = material_message_common(status, info)
    end select
  end function microdir_message

  !> PROPS(i) out of range: its name, value and the range that works.
  function bad_parameter_message(model, info, props) result(msg)
    integer, intent(in) :: model       !! HM_MODEL_* id
    real(wp), intent(in) :: info(4)    !! (index, value)
    real(wp), intent(in) :: props(:)   !! PROPS of the call
    character(len=HM_MSG_LEN) :: msg
    character(len=160) :: rng
    integer :: i
    i = 0
    if (info(1) >= 1.0_wp .and. info(1) <= real(size(props), wp)) i = nint(info(1))
    if (model == HM_MODEL_MICRODIR) then
      rng = md_param_range(i, props)
    else
      rng = param_range(i, props)
    end if
    msg = 'material constant PROPS('//num(info(1))//') = '//trim(prop_name(model, i))//' = '// &
          num(info(2), 6)//' is out of range: '//trim(rng)
  end function bad_parameter_message

  !> STATEV refused: not of this model, another NDIR, or a corrupt entry (named).
  function state_message(model, info, props) result(msg)
    integer, intent(in) :: model       !! HM_MODEL_* id
    real(wp), intent(in) :: info(4)    !! (kind, ...) as set by check_call and the models
    real(wp), intent(in) :: props(:)   !! PROPS of the call
    character(len=HM_MSG_LEN) :: msg
    integer :: i, ndir
    select case (nint(max(0.0_wp, min(9.0_wp, info(1)))))
    case (1)
      msg = 'STATEV is not a state of this model (INIT = '//num(info(2))//', MODEL = '// &
            num(info(3))//'); start from zero state variables'
    case (2)
      msg = 'STATEV was built for NDIR = '//num(info(2))//' but PROPS has NDIR = '// &
            num(info(3))//'; NDIR cannot change during an analysis'
    case (3)
      i = 0
      if (info(2) >= 1.0_wp .and. info(2) < 1.0e7_wp) i = nint(info(2))
      if (model == HM_MODEL_MICRODIR) then
        ndir = nint(prop(props, JP_NDIR))
        msg = 'STATEV is corrupt: STATEV('//num(info(2))//') = '//trim(md_state_name(i, ndir))// &
              ' = '//num(info(3), 6)//' breaks an invariant of the state (forces and strains '// &
              'finite, |g_t| <= tan(PHI_G) g_n, OMEGA >= 0, a unit cone axis when HAS_CONE = 1, '// &
              'fractions in [0, 1]); '// &
              'the state was not made by this model, or was overwritten'
      else
        ndir = nint(prop(props, IP_NDIR))
        msg = 'STATEV is corrupt: STATEV('//num(info(2))//') = '//trim(state_name(i, ndir))// &
              ' = '//num(info(3), 6)//' breaks an invariant of the state (COSA^2 + SINA^2 = 1, '// &
              'SINA > 0, L1 > 0, L2 > 0, branch lengths above 0.1 of 2 RG, |T1| <= tan(PHI_G) KN 2 RG, '// &
              'VOID_RATIO > -1, fractions in '// &
              '[0, 1]); '// &
              'the state was not made by this model, or was overwritten'
      end if
    case default
      msg = 'STATEV does not hold an initialised state of this model and NDIR, or is '// &
            'corrupt; start from zero state variables'
    end select
  end function state_message

  !> Messages that do not depend on the model.
  function material_message_common(status, info) result(msg)
    integer, intent(in) :: status
    real(wp), intent(in) :: info(4)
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
    case (HM_ERR_BAD_MODEL)
      msg = 'unknown model id PROPS(1) = '//num(info(1), 6)//'; available: 1 = '// &
            'H-microdirectional (2D, plane strain), 2 = microdirectional (3D)'
    case default
      write (msg, '(a,i0)') 'unknown status code ', status
    end select
  end function material_message_common

  !> PROPS(i), or 0 when PROPS is shorter.
  pure real(wp) function prop(props, i)
    real(wp), intent(in) :: props(:)  !! PROPS
    integer, intent(in) :: i          !! index
    prop = 0.0_wp
    if (i >= 1 .and. i <= size(props)) prop = props(i)
  end function prop

  !> The range that works for PROPS(i) of the microdirectional model.
  function md_param_range(i, props) result(txt)
    integer, intent(in) :: i           !! PROPS index
    real(wp), intent(in) :: props(:)   !! PROPS (DE_SUB's bound depends on DE_MAX)
    character(len=160) :: txt
    select case (i)
    case (JP_KN, JP_KT, JP_DENS)
      txt = 'must be finite and > 0'
    case (4)
      txt = 'must be in (0, 90) deg'
    case (JP_THETA_E)
      txt = 'must be in [0, 90) deg (0: no extinction cone)'
    case (7)
      txt = 'must be in [0, 1000]'
    case (JP_NDIR)
      txt = 'must be one of 7 13 19 25 43 55 73 85 97 151 175 217 295'
    case (JP_DE_SUB)
      txt = de_sub_range(prop(props, JP_DE_MAX))
    case (JP_DE_MAX)
      txt = 'must be 0 (the default, 0.05) or in ['//num(DE_MAX_MIN)//', '//num(DE_MAX_MAX)//']'
    case (9)
      txt = 'must be finite and >= 0'
    case default
      txt = 'must be finite'
    end select
  end function md_param_range

  !> The range that works for PROPS(i) of the H-model.
  function param_range(i, props) result(txt)
    integer, intent(in) :: i           !! PROPS index
    real(wp), intent(in) :: props(:)   !! PROPS (DE_SUB's bound depends on DE_MAX)
    character(len=160) :: txt
    select case (i)
    case (IP_KN, IP_KT, IP_RG)
      txt = 'must be finite and > 0'
    case (4, 5)
      txt = 'must be in (0, 90) deg'
    case (IP_NDIR)
      txt = 'must be a whole number from 4 to 720'
    case (IP_DE_SUB)
      txt = de_sub_range(prop(props, IP_DE_MAX))
    case (IP_DE_MAX)
      txt = 'must be 0 (the default, 0.05) or in ['//num(DE_MAX_MIN)//', '//num(DE_MAX_MAX)//']'
    case (8)
      txt = 'must be finite and >= 0'
    case (IP_LAMBDA_H)
      txt = 'must be in [0, 1000] (0: no hexagon renewal, the paper model)'
    case (IP_ALPHA_BIRTH)
      txt = 'must be 0 (births from the void ratio of the hexagons carrying force) or in (0, 90) deg'
    case default
      txt = 'must be finite'
    end select
  end function param_range

  !> The range of DE_SUB for a DE_MAX (as given in PROPS).
  function de_sub_range(de_max) result(txt)
    real(wp), intent(in) :: de_max  !! PROPS value of DE_MAX (0: the default)
    character(len=160) :: txt
    txt = 'must be 0 (the model''s default) or at least '//num(de_sub_min_for(de_max), 3)// &
          ': an increment of DE_MAX must not need more than '//num(real(MAX_SUB, wp))// &
          ' sub-increments (raise DE_SUB or lower DE_MAX)'
  end function de_sub_range

  !> A number for a message, with `digits` significant digits (default 6) and trailing zeros
  !> removed: plain (0.35, 42.8, 200000) from 0.1 to below 1e7, else scientific (2.5e17,
  !> 1e-3). Never a fixed width, so never asterisks; NaN and Inf are written as such.
  function num(x, digits) result(txt)
    real(wp), intent(in) :: x               !! value
    integer, intent(in), optional :: digits !! significant digits (1 to 17)
    character(len=:), allocatable :: txt
    character(len=48) :: buf, fmt
    integer :: d, e, i, ex
    d = 6
    if (present(digits)) d = max(1, min(17, digits))
    if (x /= x) then
      txt = 'NaN'
      return
    else if (x > huge(x)) then
      txt = 'Inf'
      return
    else if (x < -huge(x)) then
      txt = '-Inf'
      return
    end if
    if (abs(x) < 1.0e7_wp .and. x == aint(x)) then
      write (buf, '(i0)') int(x, kind=8)
      txt = trim(buf)
      return
    end if
    if (abs(x) >= 0.1_wp .and. abs(x) < 1.0e7_wp) then
      write (fmt, '(a,i0,a)') '(g0.', d, ')'
    else
      write (fmt, '(a,i0,a,i0,a)') '(es', d + 10, '.', d - 1, 'e3)'
    end if
    write (buf, fmt) x
    buf = adjustl(buf)
    e = index(buf, 'E')
    if (e == 0) e = len_trim(buf) + 1
    ! strip trailing zeros (and a trailing point) of the mantissa
    i = e - 1
    if (index(buf(1:i), '.') > 0) then
      do while (i > 1 .and. buf(i:i) == '0')
        i = i - 1
      end do
      if (buf(i:i) == '.') i = i - 1
    end if
    if (e > len_trim(buf)) then
      txt = buf(1:i)
    else
      read (buf(e + 1:len_trim(buf)), *) ex
      write (fmt, '(i0)') ex
      txt = buf(1:i)//'e'//trim(fmt)
    end if
  end function num

end module hm_material
