!> The H-microdirectional model (MODEL = 1, paper section 3) behind the model contract
!> (material/hm_contract): PROPS validation, the first call's initial state, the checks of a
!> later call's state, the update (hmod_physics) and the model's messages.
!> Internal convention: compression positive, 3D Voigt (11, 22, 33, 12, 13, 23), engineering
!> shear; the model is 2D and uses the in-plane components (11, 22, 12).
module hmod_model
  use hm_kinds, only: wp, deg, finite
  use hm_status, only: HM_OK, HM_ERR_NO_CONVERGENCE, HM_ERR_INADMISSIBLE_INITIAL, &
                       HM_ERR_INITIAL_STRESS, HM_ERR_STIFFNESS_RANGE, HM_ERR_OUT_OF_PLANE, &
                       HM_ERR_STATE
  use hm_text, only: num
  use hm_tensor, only: strain_emax_2d
  use hm_checks, only: HM_MSG_LEN, PROP_NAME_LEN, PROP_UNIT_LEN, PROP_DESC_LEN, STATE_NAME_LEN, &
                       STATE_UNIT_LEN, STATE_DESC_LEN, check_call, params_info, prop, &
                       state_message, state_entry
  use hm_contract, only: material_model, model_info
  use hmod_props, only: HMOD_ID, hmod_params, hmod_params_from_props, hmod_prop_info, &
                        hmod_prop_range, HMOD_NPROPS, HMOD_NPROPS_MIN, HP_NDIR, HP_KN, HP_RG, &
                        RENEW_PACKING
  use hmod_state, only: hmod_nstatv, hmod_state_info, hmod_state_ok, HMOD_NHEADER, HS_FRAC_SLIDE
  use hmod_physics, only: hmodel_init, hmodel_update, hmodel_update_dirs, hmodel_substeps, &
                          isotropic_ratio
  use hm_circle, only: circle_directions
  implicit none
  private

  !> Out-of-plane strain increments (33, 13, 23) are accepted by the 2D model up to this
  !> fraction of the in-plane increment (round-off of hosts that expand plane strain to 3D).
  real(wp), parameter, public :: OOP_TOL = 1.0e-8_wp
  !> Largest dimensionless contact stiffness kn/(2 rg p) of the H-model at its initial mean
  !> pressure p. Normal forces are kn times overlaps taken from branch lengths of order 2 rg, so
  !> their relative round-off is about eps kn/(2 rg p) (2.2e-6 at this bound): beyond it the
  !> overlaps cannot be represented in double precision and the stress would be wrong without
  !> notice (at 1e17 it is 6 % off, at 1e20 every force is zero).
  real(wp), parameter, public :: KAPPA_MAX = 1.0e10_wp

  !> The invariants hmod_state_ok checks, for the message of a corrupt state.
  character(len=*), parameter :: INVARIANTS = 'COSA^2 + SINA^2 = 1, SINA > 0, L1 > 0, L2 > 0, '// &
       'branch lengths above 0.1 of 2 RG, |T1| <= tan(PHI_G) KN 2 RG, VOID_RATIO > -1 '// &
       '(and <= 10 with RENEW_RULE 1, 3, 5, 7), fractions in [0, 1]'

  !> Largest packing void ratio (STATEV 4) a state read by the packing rules may hold [choice:
  !> (1 + e) = (1 + e0) exp(-eps_v) with e0 <= 0.654 (the loosest isotropic packing of Eq. 24)
  !> reaches 11 only after a volumetric strain of -1.9, a sample 6.6 times its volume, no
  !> granular state; a larger value is a corrupt state, not a loose sand, and would be read as
  !> births at the bound of the birth angle without notice]
  real(wp), parameter :: VOID_MAX_PACKING = 10.0_wp

  !> The H-microdirectional model (hm_contract).
  type, extends(material_model), public :: hmod_material
  contains
    procedure, nopass :: info => hmod_info
    procedure, nopass :: prop_info => hmod_prop_info
    procedure, nopass :: check_props => hmod_check_props
    procedure, nopass :: state_info => hmod_state_info
    procedure, nopass :: update => hmod_update
    procedure, nopass :: message => hmod_message
    procedure, nopass :: prop_range => hmod_prop_range
    procedure :: update_batch => hmod_update_batch
  end type hmod_material

  public :: admissible_alpha0_range

contains

  !> Id, title and sizes (hm_contract).
  pure function hmod_info() result(mi)
    type(model_info) :: mi
    ! [choice] hosts with a fixed parameter table (PLAXIS UDSM) get the paper model's 10 entries
    ! without the optional renewal entries: existing projects keep their table; the renewal is
    ! reached through the UMAT and C interfaces (docs/critical_state.md)
    mi = model_info(id=HMOD_ID, name='H-microdirectional', &
                    title='H-microdirectional (2D, plane strain)', &
                    nprops_min=HMOD_NPROPS_MIN, nprops_max=HMOD_NPROPS, &
                    nprops_host=HMOD_NPROPS_MIN, nheader=HMOD_NHEADER, dims=2, islide=HS_FRAC_SLIDE, &
                    nstatv_rule='7 + 5*NDIR; 7 + 18*NDIR with renewal')
  end function hmod_info

  !> PROPS of this model: their STATEV layout (hm_contract).
  pure subroutine hmod_check_props(props, nstatv, ndir, ncoh, status, info)
    real(wp), intent(in) :: props(:)   !! PROPS
    integer, intent(out) :: nstatv     !! state variables needed (0 if invalid)
    integer, intent(out) :: ndir       !! directions
    integer, intent(out) :: ncoh       !! cohorts per direction
    integer, intent(out) :: status     !! HM_OK or a configuration error
    real(wp), intent(out) :: info(4)   !! details for the message
    type(hmod_params) :: par
    call checked_params(props, par, status, info)
    ndir = par%ndir
    ncoh = par%ncoh
    nstatv = merge(hmod_nstatv(par%ndir, par%ncoh), 0, status == HM_OK)
  end subroutine hmod_check_props

  !> PROPS validated, with the details of a refusal.
  pure subroutine checked_params(props, par, status, info)
    real(wp), intent(in) :: props(:)         !! PROPS
    type(hmod_params), intent(out) :: par    !! validated parameters
    integer, intent(out) :: status           !! HM_OK or a configuration error
    real(wp), intent(out) :: info(4)         !! details for the message
    integer :: bad
    call hmod_params_from_props(props, par, status, bad)
    info = params_info(props, status, bad, HMOD_NPROPS_MIN)
  end subroutine checked_params

  !> One update of the H-microdirectional model (MODEL = 1), 2D plane strain (hm_contract).
  pure subroutine hmod_update(props, statev, sig, deps, ddsdde, nsub, status, info, sig_start)
    real(wp), intent(in) :: props(:)         !! PROPS (see hmod_props)
    real(wp), intent(inout) :: statev(:)     !! STATEV (see hmod_state)
    real(wp), intent(inout) :: sig(6)        !! stress, compression positive
    real(wp), intent(in) :: deps(6)          !! strain increment, compression positive
    real(wp), intent(out) :: ddsdde(6, 6)    !! consistent tangent d sig / d deps
    integer, intent(out) :: nsub             !! sub-increments used
    integer, intent(out) :: status           !! HM_OK or an HM_ERR_* code
    real(wp), intent(out) :: info(4)         !! details for the message
    real(wp), intent(out) :: sig_start(6)    !! stress at the start of the increment
    type(hmod_params) :: par

    call checked_params(props, par, status, info)
    if (status /= HM_OK) then
      sig_start = sig
      ddsdde = 0.0_wp
      nsub = 0
      return
    end if
    call hmod_update_par(par, statev, sig, deps, ddsdde, nsub, status, info, sig_start)
  end subroutine hmod_update

  !> Many points with the same PROPS (hm_contract: update_batch): PROPS validated once, the
  !> direction set computed once (without renewal), then every point as hmod_update makes it,
  !> bit for bit (the same operations on the same values).
  pure subroutine hmod_update_batch(self, props, statev, sig, deps, ddsdde, nsub, status, info, &
                                    sig_start)
    class(hmod_material), intent(in) :: self               !! the model
    real(wp), intent(in) :: props(:)                       !! PROPS, shared by all points
    real(wp), intent(inout), contiguous :: statev(:, :)    !! STATEV (NSTATV, npt)
    real(wp), intent(inout), contiguous :: sig(:, :)       !! stress (6, npt), compression +
    real(wp), intent(in), contiguous :: deps(:, :)         !! strain increment (6, npt)
    real(wp), intent(out), contiguous :: ddsdde(:, :, :)   !! tangent (6, 6, npt)
    integer, intent(out) :: nsub(:)                        !! sub-increments used, per point
    integer, intent(out) :: status(:)                      !! HM_OK or an HM_ERR_* code, per point
    real(wp), intent(out), contiguous :: info(:, :)        !! details (4, npt)
    real(wp), intent(out), contiguous :: sig_start(:, :)   !! stress at the start (6, npt)
    type(hmod_params) :: par
    real(wp), allocatable :: pnw(:, :)
    real(wp) :: inf(4)
    integer :: i, st, ierr

    call checked_params(props, par, st, inf)
    do i = 1, size(status)
      status(i) = st
      info(:, i) = inf
    end do
    if (st /= HM_OK) then
      sig_start = sig
      ddsdde = 0.0_wp
      nsub = 0
      return
    end if
    ! (each point's sig_start, ddsdde and nsub are set by hmod_update_par: the tangent zeroed
    ! there, on its explicit 6x6 shape, is a few vector stores; on the (6, 6, npt) array here it
    ! was a library call per column)
    ierr = 1
    if (par%ncoh == 1) allocate (pnw(par%ndir, 4), stat=ierr)
    if (ierr == 0) then
      ! (columns 1-3: n (x) n, column 4: the weights)
      call circle_directions(par%ndir, pnw(:, 1:3), pnw(:, 4))
      do i = 1, size(status)
        call hmod_update_par(par, statev(:, i), sig(:, i), deps(:, i), ddsdde(:, :, i), nsub(i), &
                             status(i), info(:, i), sig_start(:, i), pnw(:, 1:3), pnw(:, 4))
      end do
    else
      ! (renewal, whose update makes its own directions; or no memory for them)
      do i = 1, size(status)
        call hmod_update_par(par, statev(:, i), sig(:, i), deps(:, i), ddsdde(:, :, i), nsub(i), &
                             status(i), info(:, i), sig_start(:, i))
      end do
    end if
  end subroutine hmod_update_batch

  !> hmod_update on validated parameters; with (pn, w), the direction set of circle_directions
  !> for par%ndir (given by a batch, NCOH = 1 only), else made by the update.
  pure subroutine hmod_update_par(par, statev, sig, deps, ddsdde, nsub, status, info, sig_start, &
                                  pn, w)
    type(hmod_params), intent(in) :: par     !! validated parameters
    real(wp), intent(inout) :: statev(:)     !! STATEV (see hmod_state)
    real(wp), intent(inout) :: sig(6)        !! stress, compression positive
    real(wp), intent(in) :: deps(6)          !! strain increment, compression positive
    real(wp), intent(out) :: ddsdde(6, 6)    !! consistent tangent d sig / d deps (zero if refused)
    integer, intent(out) :: nsub             !! sub-increments used (zero if refused)
    integer, intent(out) :: status           !! HM_OK or an HM_ERR_* code
    real(wp), intent(inout) :: info(4)       !! details for the message (those of checked_params)
    real(wp), intent(out) :: sig_start(6)    !! stress at the start of the increment
    real(wp), intent(in), optional, contiguous :: pn(:, :)   !! circle_directions: n (x) n (-)
    real(wp), intent(in), optional, contiguous :: w(:)       !! circle_directions: weights (-)
    real(wp) :: sig2(3), sig0(3), d2(3), dd2(3, 3), scale, emax, p, kappa
    integer :: need, i, bad
    logical :: first

    sig_start = sig
    ddsdde = 0.0_wp
    nsub = 0
    need = hmod_nstatv(par%ndir, par%ncoh)
    d2 = deps([1, 2, 4])
    emax = 0.0_wp
    ! (finite() written out: it is not inlined across modules, and this runs on every call)
    if (all(abs(deps) <= huge(deps))) then
      scale = maxval(abs(d2))
      if (size(statev) >= need .and. &
          max(abs(deps(3)), abs(deps(5)), abs(deps(6))) > OOP_TOL*scale + 1.0e-300_wp) then
        status = HM_ERR_OUT_OF_PLANE
        info(1:3) = deps([3, 5, 6])
        return
      end if
      emax = strain_emax_2d(d2)
    end if
    call check_call(statev, need, HMOD_ID, par%ndir, deps, emax, par%de_max, first, &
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
      ! (the packing rules read STATEV 4 as the packing's void ratio, births at its density:
      ! at most VOID_MAX_PACKING)
      bad = hmod_state_ok(statev, par%ndir, par%mu*par%kn*par%d0*(1.0_wp + 1.0e-9_wp), &
                          0.1_wp*par%d0, par%ncoh, &
                          merge(VOID_MAX_PACKING, huge(1.0_wp), &
                                iand(par%renew_rule, RENEW_PACKING) /= 0))
      !</check-cost>
      if (bad /= 0) then
        status = HM_ERR_STATE
        info(1:3) = [3.0_wp, real(bad, wp), statev(bad)]
        return
      end if
      ! hmodel_update writes statev only once the update is known to be finite
      if (present(pn)) then
        call hmodel_update_dirs(par, pn, w, d2, statev(1:need), sig2, dd2, status, info)
      else
        call hmodel_update(par, d2, statev(1:need), sig2, dd2, status, info, sig([1, 2, 4]))
      end if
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
  end subroutine hmod_update_par

  !> First call of the H-model: build the state from sig0 in a copy (of the entries the model
  !> needs, NSTATV-independent), apply the first increment to it, and commit it only on success.
  pure subroutine first_update(par, sig0, d2, statev, sig2, dd2, sig_start, status, info)
    type(hmod_params), intent(in) :: par     !! parameters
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
    call hmodel_update(par, d2, st, sig2, dd2, status, info, s0)
    if (status /= HM_OK) return
    sig_start = [s0(1), s0(2), 0.5_wp*(s0(1) + s0(2)), s0(3), 0.0_wp, 0.0_wp]
    statev = st
  end subroutine first_update

  !> Range of alpha_0 for which an isotropic state has admissible forces (|T1| <= tan(phi_g) N1):
  !> bisection on the closed form of hmod_physics:isotropic_ratio. Returns amin > amax if empty.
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

  !> A message a user can act on, for a status code of the H-model and its info values. Numbers
  !> are written with num() (never a fixed width, so never Fortran's overflow asterisks).
  function hmod_message(status, info, props) result(msg)
    integer, intent(in) :: status      !! HM_* code
    real(wp), intent(in) :: info(4)    !! details returned with it
    real(wp), intent(in) :: props(:)   !! PROPS of the call (for names and ranges)
    character(len=HM_MSG_LEN) :: msg
    type(hmod_material) :: me   ! (for the contract's names of PROPS and STATEV entries)
    real(wp) :: amin, amax
    select case (status)
    case (HM_ERR_NO_CONVERGENCE)
      if (info(1) >= 1.0_wp) then
        msg = 'the hexagon solve failed at direction '//num(info(1))//' (theta = '// &
              num(info(2), 5)//' deg): increment refused, stress and state unchanged; '// &
              'cut the time step back'
      else if (info(4) == 1.0_wp) then
        msg = 'could not allocate the work arrays of the update with hexagon renewal: '// &
              'increment refused, stress and state unchanged'
      else
        msg = 'the update gave a non-finite stress, tangent or state: increment refused, '// &
              'stress and state unchanged; cut the time step back'
      end if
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
            ' (KN = '//num(prop(props, HP_KN))//', RG = '//num(prop(props, HP_RG))// &
            '); the contact overlaps p/kn would be below '//num(1.0_wp/info(2), 2)// &
            ' of the grain size and the forces would lose their precision. kn/(2 rg p) '// &
            'must be at most '//num(info(2), 2)//': lower KN, or check the units of KN, RG '// &
            'and the stress (one system for all)'
    case (HM_ERR_OUT_OF_PLANE)
      msg = 'out-of-plane strain increments (33, 13, 23) = ('//num(-info(1))//', '// &
            num(-info(2))//', '//num(-info(3))//') are not zero: the H-microdirectional '// &
            'model is 2D (plane strain) and cannot be used with 3D elements'
    case (HM_ERR_STATE)
      msg = state_message(info, me%state_name(state_entry(info), props), INVARIANTS)
    case default
      msg = me%shared_message(status, info, props)
    end select
  end function hmod_message

end module hmod_model
