!> The microdirectional material (paper section 2, docs/microdir.md): the loop over contact
!> directions of the half sphere, fabric evolution, extinction cone, sub-increments, Love
!> averaging (Eq. 2) and the consistent tangent, plus the initial state.
!> Internal convention: compression positive, 3D Voigt (11, 22, 33, 12, 13, 23), engineering
!> shear strains, tensor shear stresses.
!>
!> Stress scale [choice]. With N_v contacts per unit volume, omega(n) = N_v omegar(n)/(2 pi)
!> (omegar the density relative to the initial isotropic one) and g = 2 r_g N_v F, Eq. 2 becomes
!>     sigma = sym sum_k w_k omegar_k g_k (x) n_k          (w_k: weights of the rule, sum 1)
!> (the symmetric part: the non-symmetric part of Love's sum vanishes at equilibrium of the
!> real assembly, the directional model does not enforce it). The constitutive response then
!> depends on kn, kt only through E_n = kn DENS, E_t = kt DENS with DENS = (2 r_g)^2 N_v:
!> r_g and N_v separately do not matter.
!>
!> Kinematics (Eq. 4): dv = du/(2 r_g) = deps . n, split into dv_n = n.deps.n and
!> dv_t = (t1.deps.n, t2.deps.n). Contact law (Eq. 5): mdir_contact.
!>
!> Fabric [choice]: d omegar / omegar = LAMBDA deps_nn (deps_nn = n.deps.n, compression
!> positive: the density grows along contractive, shrinks along dilative directions), integrated
!> exactly per sub-increment. New contacts carry the mean force of their direction (Eq. 3).
!>
!> Extinction cone [choice]: axis a = the major (most compressive) principal direction of the
!> strain accumulated since the initial state, evaluated at the end of each sub-increment. It
!> exists only when the largest principal strain is distinct from the second one (otherwise,
!> e.g. at the isotropic initial state or in triaxial extension, there is no cone). Directions
!> inside the cone are extinct: they take no increment of force or density (they are removed
!> from the incremental integrals of Eq. 3) and keep the force they had when they entered it;
!> a direction leaving the cone resumes with that force. The stress therefore never jumps when
!> the cone appears or moves, and the isotropic initial state is exact. The cone boundary is
!> smeared over one direction cell (cone_fraction): a direction whose cell straddles it takes
!> the fraction of its increment that lies outside, so that the response depends continuously
!> on THETA_E and on the axis instead of jumping as directions cross the boundary.
module mdir_physics
  use hm_kinds, only: wp
  use hm_status, only: HM_OK, HM_ERR_INADMISSIBLE_INITIAL, HM_ERR_INITIAL_STRESS, &
                       HM_ERR_NO_CONVERGENCE
  use mdir_props, only: mdir_params, MDIR_ID
  use hm_checks, only: S_INIT, S_MODEL, S_NDIR
  use mdir_state, only: MDS_NCONT, MDS_FRAC_SLIDE, MDS_FRAC_OPEN, MDS_NSUB, &
                      MDS_FRAC_CONE, MDS_EPS, MDS_AXIS, MDS_HAS_CONE, MDB_GN, MDB_GT1, MDB_GT2, MDB_OMEGA, &
                      mdir_block_start
  use hm_sphere, only: sphere_rule, sphere_rule_columns
  use hm_substep, only: substep_count
  use hm_tensor, only: sym_eigen, strain_tensor, strain_emax, voigt_rows
  use mdir_contact, only: contact_params, contact_steps, CONTACT_STICK, CONTACT_SLIDE, CONTACT_OPEN
  implicit none
  private

  real(wp), parameter :: CONE_RTOL = 1.0e-6_wp !! relative gap of the two largest principal strains
  real(wp), parameter :: CONE_ATOL = 1.0e-12_wp !! absolute gap below which there is no cone axis

  ! Columns of the real work array of microdir_update (md_directions' arguments)
  integer, parameter :: NL = 4   !! lanes of the Love sums (md_directions; every rule has more)
  integer, parameter :: WA_RULE = 0, WA_Q = 10, WA_DV = 28, WA_Z = 31, WA_ZN = 34, WA_D = 37, &
                        WA_JAC = 40, WA_JZ = 45, WA_JX = 52, WA_OM = 77, WA_JOM = 78, &
                        WA_EF = 79, WA_EP = 80, WA_CLO = 81, WA_CHI = 82, WA_RDC = 83, &
                        WA_FR = 84, WA_DFDC = 85, WA_SG = 86, WA_COLS = 86

  public :: microdir_init, microdir_update, microdir_substeps, microdir_fabric
  !> columns of microdir_update's real work array (one row a direction)
  integer, parameter, public :: MDIR_WORK_COLS = WA_COLS
  public :: cone_axis

contains

  !> The contact law's constants of the parameters.
  pure function contact_constants(par) result(cp)
    type(mdir_params), intent(in) :: par   !! parameters
    type(contact_params) :: cp
    cp = contact_params(en=par%en, et=par%et, mu=par%mu)
  end function contact_constants




  !> Number of sub-increments: largest principal magnitude over DE_SUB, rounded up (>= 1).
  pure integer function microdir_substeps(par, deps)
    type(mdir_params), intent(in) :: par  !! parameters
    real(wp), intent(in) :: deps(6)     !! strain increment
    microdir_substeps = substep_count(strain_emax(deps), par%de_sub)
  end function microdir_substeps

  !> Cone axis of an accumulated strain: the principal direction of its largest (most
  !> compressive) principal value, when that value is distinct from the second one.
  pure subroutine cone_axis(eps, axis, has)
    real(wp), intent(in) :: eps(6)     !! accumulated strain, compression positive
    real(wp), intent(out) :: axis(3)   !! unit axis (0 when there is none)
    logical, intent(out) :: has        !! whether the axis is defined
    real(wp) :: lam(3), v(3, 3)
    call sym_eigen(strain_tensor(eps), lam, v)
    has = lam(1) - lam(2) > CONE_RTOL*maxval(abs(lam)) + CONE_ATOL
    axis = 0.0_wp
    if (has) axis = v(:, 1)
  end subroutine cone_axis


  !> Regime of a stored contact state (for directions not updated in a call).
  pure integer function stored_regime(mu, gn, gt1, gt2)
    real(wp), intent(in) :: mu             !! tan(phi_g) (-)
    real(wp), intent(in) :: gn, gt1, gt2   !! state (stress)
    if (.not. (gn > 0.0_wp)) then
      stored_regime = CONTACT_OPEN
    else if (sqrt(gt1**2 + gt2**2) >= mu*gn*(1.0_wp - 1.0e-12_wp)) then
      stored_regime = CONTACT_SLIDE
    else
      stored_regime = CONTACT_STICK
    end if
  end function stored_regime

  !> Initial state for a target stress sig0 (compression positive, tensor shear) [choice]:
  !> normal forces only, gn(n) = n.B.n with B = 3 p I + 7.5 dev(sig0), p = tr(sig0)/3, the
  !> solution of sum_k w_k gn_k n_k n_k = sig0 for any rule of degree >= 5 (it integrates
  !> n n n n exactly: <n n n n> : B = (tr B I + 2 B)/15). An isotropic sig0 = p I gives
  !> gn = 3 p in every direction and sigma = p I to round-off. omegar = 1, no cone, EPS = 0.
  !> Not admissible (HM_ERR_INADMISSIBLE_INITIAL) when some gn would be negative (tension).
  pure subroutine microdir_init(par, sig0, statev, sig, status, info)
    type(mdir_params), intent(in) :: par     !! parameters
    real(wp), intent(in) :: sig0(6)        !! target stress, compression positive
    real(wp), intent(inout) :: statev(:)   !! state, written on success only
    real(wp), intent(out) :: sig(6)        !! stress of the initial state (Love average)
    integer, intent(out) :: status         !! HM_OK or an error code
    real(wp), intent(out) :: info(4)       !! details for the message
    real(wp) :: n(3, par%ndir), t1(3, par%ndir), t2(3, par%ndir), w(par%ndir), q(6, 3)
    real(wp) :: p, b(6), gn(par%ndir)
    integer :: k, nd, ig

    info = 0.0_wp
    sig = 0.0_wp
    nd = par%ndir
    p = (sig0(1) + sig0(2) + sig0(3))/3.0_wp
    if (.not. (p > 0.0_wp)) then
      status = HM_ERR_INITIAL_STRESS
      info(1:3) = sig0(1:3)
      return
    end if
    call sphere_rule(nd, n, t1, t2, w)
    b = 7.5_wp*sig0
    b(1:3) = b(1:3) - 7.5_wp*p + 3.0_wp*p
    if (all(sig0(1:3) == p) .and. all(sig0(4:6) == 0.0_wp)) b = [3.0_wp*p, 3.0_wp*p, 3.0_wp*p, &
                                                                  0.0_wp, 0.0_wp, 0.0_wp]
    do k = 1, nd
      call voigt_rows(n(:, k), t1(:, k), t2(:, k), q)
      ! n.B.n with B in Voigt tensor components: off-diagonal terms count twice
      gn(k) = dot_product(q(1:3, 1), b(1:3)) + 2.0_wp*dot_product(q(4:6, 1), b(4:6))
      if (.not. (gn(k) > 0.0_wp)) then
        status = HM_ERR_INADMISSIBLE_INITIAL
        info = [real(k, wp), gn(k), p, -1.0_wp]
        return
      end if
      sig = sig + (w(k)*gn(k))*q(:, 1)
    end do

    statev(S_INIT) = 1.0_wp
    statev(S_MODEL) = real(MDIR_ID, wp)
    statev(S_NDIR) = real(nd, wp)
    statev(MDS_NCONT) = 1.0_wp
    statev(MDS_FRAC_SLIDE) = 0.0_wp
    statev(MDS_FRAC_OPEN) = 0.0_wp
    statev(MDS_NSUB) = 0.0_wp
    statev(MDS_FRAC_CONE) = 0.0_wp
    statev(MDS_EPS:MDS_EPS + 5) = 0.0_wp
    statev(MDS_AXIS:MDS_AXIS + 2) = 0.0_wp
    statev(MDS_HAS_CONE) = 0.0_wp
    ig = mdir_block_start(MDB_GN, nd) - 1
    statev(ig + 1:ig + nd) = gn
    ig = mdir_block_start(MDB_GT1, nd) - 1
    statev(ig + 1:ig + nd) = 0.0_wp
    ig = mdir_block_start(MDB_GT2, nd) - 1
    statev(ig + 1:ig + nd) = 0.0_wp
    ig = mdir_block_start(MDB_OMEGA, nd) - 1
    statev(ig + 1:ig + nd) = 1.0_wp
    status = HM_OK
  end subroutine microdir_init

  !> Fraction of the cell of a direction that lies inside the extinction cone [choice]: the
  !> cell of direction k is taken as a spherical cap of the solid angle it represents,
  !> 1 - cos(rho_k) = w_k (half sphere of area 2 pi, weights summing to 1), and the fraction
  !> ramps linearly in c = |n.a| from cos(theta_e + rho_k) (cell outside) to
  !> cos(max(theta_e - rho_k, 0)) (cell inside). Returns f in [0, 1] and df/dc.
  pure subroutine cone_fraction(c, clo, chi, f, dfdc)
    real(wp), intent(in) :: c          !! |n.a| (-)
    real(wp), intent(in) :: clo, chi   !! cosines where the ramp starts and ends (-)
    real(wp), intent(out) :: f, dfdc   !! fraction in the cone and its derivative (-)
    if (c <= clo) then
      f = 0.0_wp
      dfdc = 0.0_wp
    else if (c >= chi) then
      f = 1.0_wp
      dfdc = 0.0_wp
    else
      dfdc = 1.0_wp/(chi - clo)
      f = (c - clo)*dfdc
    end if
  end subroutine cone_fraction

  !> Cone limits of every direction of a rule (see cone_fraction).
  pure subroutine cone_limits(theta_e, w, clo, chi)
    real(wp), intent(in) :: theta_e     !! cone half-angle (rad)
    real(wp), intent(in) :: w(:)        !! weights of the rule (-)
    real(wp), intent(out) :: clo(:), chi(:)  !! ramp limits in |n.a| (-)
    real(wp) :: ce, se, cr, sr, f
    integer :: k
    ce = cos(theta_e)
    se = sin(theta_e)
    do k = 1, size(w)
      cr = 1.0_wp - w(k)                  ! cos(rho_k)
      sr = sqrt(w(k)*(2.0_wp - w(k)))     ! sin(rho_k)
      clo(k) = max(ce*cr - se*sr, 0.0_wp) ! cos(min(theta_e + rho, pi/2))
      ! cos(theta_e - rho) when theta_e > rho, else 1 (by a factor 0 or 1: no branch)
      f = 0.5_wp - sign(0.5_wp, (ce*sr) - (se*cr))   ! (each product rounded: the test as written)
      chi(k) = f*(ce*cr + se*sr) + (1.0_wp - f)
    end do
  end subroutine cone_limits

  !> Update stress and state for a strain increment and return the consistent tangent.
  !>
  !> The increment is split into NSUB equal sub-increments (microdir_substeps). In each, the
  !> cone axis a is evaluated from the accumulated strain at its end; direction k takes the
  !> fraction (1 - f_k) of its increment, f_k the part of its cell inside the cone
  !> (cone_fraction: 1 deep inside, extinct; 0 outside), through the contact step of mdir_contact,
  !> and its density grows by exp(LAMBDA (1 - f_k) dv_n / NSUB). The sensitivities of
  !> (gn, gt1, gt2, omegar) to the strain increment are carried through the sub-increments,
  !> including those of f_k through the axis (first-order perturbation of the eigenvector,
  !> da = sum_j v_j (v_j.dE.a)/(l_1 - l_j)), so DDSDDE is the exact derivative of the update
  !> performed, away from regime switches. Stress: Eq. 2 as sum_k w_k omegar_k sym(g_k (x) n_k).
  !>
  !> The work is done by md_directions on per-direction work arrays (one direction a row, one
  !> quantity a column: loops over the directions that vectorise), on the heap: they hold about
  !> 90 values a direction (210 KiB at NDIR = 295), and the stack of a host thread stays small
  !> (two allocations a call, negligible beside the per-direction work of this model).
  pure subroutine microdir_update(par, deps, statev, sig, ddsdde, status, info, wa, wia, ready)
    type(mdir_params), intent(in) :: par       !! parameters
    real(wp), intent(in) :: deps(6)          !! strain increment, compression positive
    real(wp), intent(inout) :: statev(:)     !! state (see mdir_state)
    real(wp), intent(out) :: sig(6)          !! new stress, compression positive
    real(wp), intent(out) :: ddsdde(6, 6)    !! d sig / d deps
    integer, intent(out) :: status           !! HM_OK (HM_ERR_NO_CONVERGENCE: no memory)
    real(wp), intent(out) :: info(4)         !! 0 (info(4) = 1: the allocation failed)
    !> work arrays (par%ndir, MDIR_WORK_COLS) and (par%ndir, 3) given by the caller (a batch of
    !> points allocates them once), else allocated here
    real(wp), intent(inout), optional, contiguous :: wa(:, :)
    integer, intent(inout), optional, contiguous :: wia(:, :)
    !> with wa: .true. if wa holds the columns of par that depend on PROPS and the directions
    !> only (md_setup: an earlier call of a batch of points made them); set .true. on return
    logical, intent(inout), optional :: ready
    real(wp), allocatable :: a(:, :)
    integer, allocatable :: ia(:, :)
    integer :: nd, ierr
    logical :: rdy

    info = 0.0_wp
    sig = 0.0_wp
    ddsdde = 0.0_wp
    nd = par%ndir
    if (present(wa) .and. present(wia)) then
      rdy = .false.
      if (present(ready)) rdy = ready
      call md_work(par, deps, statev, sig, ddsdde, nd, wa, wia, rdy)
      if (present(ready)) ready = .true.
      status = HM_OK
      return
    end if
    allocate (a(nd, WA_COLS), stat=ierr)
    if (ierr == 0) allocate (ia(nd, 3), stat=ierr)
    if (ierr /= 0) then
      status = HM_ERR_NO_CONVERGENCE
      info(4) = 1.0_wp
      return
    end if
    call md_work(par, deps, statev, sig, ddsdde, nd, a, ia, .false.)
    status = HM_OK
  end subroutine microdir_update

  !> md_directions on the columns of the work arrays a, ia.
  pure subroutine md_work(par, deps, statev, sig, ddsdde, nd, a, ia, ready)
    type(mdir_params), intent(in) :: par     !! parameters
    real(wp), intent(in) :: deps(6)          !! strain increment, compression positive
    real(wp), intent(inout) :: statev(:)     !! state (see mdir_state)
    real(wp), intent(out) :: sig(6)          !! new stress, compression positive
    real(wp), intent(out) :: ddsdde(6, 6)    !! d sig / d deps
    integer, intent(in) :: nd                !! number of directions
    real(wp), intent(inout) :: a(nd, WA_COLS)  !! work space
    integer, intent(inout) :: ia(nd, 3)      !! work space
    logical, intent(in) :: ready             !! a holds md_setup's columns already
    call md_directions(par, deps, statev, sig, ddsdde, nd, ready, &
                       a(:, WA_RULE + 1:WA_RULE + 10), &
                       a(:, WA_Q + 1:WA_Q + 18), a(:, WA_DV + 1:WA_DV + 3), &
                       a(:, WA_Z + 1:WA_Z + 3), a(:, WA_ZN + 1:WA_ZN + 3), &
                       a(:, WA_D + 1:WA_D + 3), a(:, WA_JAC + 1:WA_JAC + 5), &
                       a(:, WA_JZ + 1:WA_JZ + 7), a(:, WA_JX + 1:WA_JX + 18), &
                       a(:, WA_JX + 19:WA_JX + 24), &
                       a(:, WA_OM), a(:, WA_JOM), a(:, WA_EF), a(:, WA_EP), a(:, WA_CLO), &
                       a(:, WA_CHI), a(:, WA_RDC), a(:, WA_FR), a(:, WA_DFDC), a(:, WA_SG), &
                       ia(:, 1), ia(:, 2), ia(:, 3))
  end subroutine md_work

  !> What md_directions needs of PROPS and the direction set only: the rule, the Voigt rows
  !> (voigt_rows, Eq. 4) and, with the cone, its ramp limits (cone_limits) and 1/(chi - clo).
  !> Made by the first point of a batch (mdir_model: mdir_update_batch), kept by the others
  !> (no point writes them): one copy of this code for both, so the same values.
  pure subroutine md_setup(par, nd, rule, q, clo, chi, rdc)
    type(mdir_params), intent(in) :: par     !! parameters
    integer, intent(in) :: nd                !! number of directions
    real(wp), intent(out) :: rule(nd, 10)    !! n, t1, t2, w (sphere_rule_columns) (-)
    real(wp), intent(out) :: q(nd, 18)       !! Voigt rows pn, pt1, pt2: q(k, 6 (a - 1) + i) (-)
    ! (clo, chi, rdc are set with the cone only)
    real(wp), intent(inout) :: clo(nd), chi(nd)  !! ramp limits of cone_fraction (-)
    real(wp), intent(inout) :: rdc(nd)       !! 1/(chi - clo) (0 when the ramp is empty) (-)
    real(wp) :: nx, ny, nz, tx, ty, tz, bx, by, bz, f
    integer :: k
    call sphere_rule_columns(nd, rule)
    ! Voigt rows (voigt_rows), Eq. 4
    !GCC$ ivdep
    do k = 1, nd
      nx = rule(k, 1)
      ny = rule(k, 2)
      nz = rule(k, 3)
      tx = rule(k, 4)
      ty = rule(k, 5)
      tz = rule(k, 6)
      bx = rule(k, 7)
      by = rule(k, 8)
      bz = rule(k, 9)
      q(k, 1) = nx*nx
      q(k, 2) = ny*ny
      q(k, 3) = nz*nz
      q(k, 4) = nx*ny
      q(k, 5) = nx*nz
      q(k, 6) = ny*nz
      q(k, 7) = tx*nx
      q(k, 8) = ty*ny
      q(k, 9) = tz*nz
      q(k, 10) = 0.5_wp*(tx*ny + ty*nx)
      q(k, 11) = 0.5_wp*(tx*nz + tz*nx)
      q(k, 12) = 0.5_wp*(ty*nz + tz*ny)
      q(k, 13) = bx*nx
      q(k, 14) = by*ny
      q(k, 15) = bz*nz
      q(k, 16) = 0.5_wp*(bx*ny + by*nx)
      q(k, 17) = 0.5_wp*(bx*nz + bz*nx)
      q(k, 18) = 0.5_wp*(by*nz + bz*ny)
    end do
    if (par%theta_e > 0.0_wp) then
      call cone_limits(par%theta_e, rule(:, 10), clo, chi)
      ! 1/(chi - clo), 0 for an empty ramp (chi = clo; chi - clo is in [0, 1]): no branch
      do k = 1, nd
        f = 0.5_wp - sign(0.5_wp, clo(k) - chi(k))
        rdc(k) = f*(1.0_wp/((chi(k) - clo(k)) + (1.0_wp - f)))
      end do
    end if
  end subroutine md_setup

  !> The update of microdir_update on its work arrays (one direction a row; every argument
  !> after ready is work space, in no particular state on entry, but rule, q, clo, chi and rdc,
  !> which hold md_setup's values on entry when ready, else are made here by md_setup).
  pure subroutine md_directions(par, deps, statev, sig, ddsdde, nd, ready, rule, q, dv, z, zn, d, &
                                jac, jz, jx, jomx, om, jom, ef, ep, clo, chi, rdc, fr, dfdc, sg, &
                                reg, regn, hasx)
    type(mdir_params), intent(in) :: par     !! parameters
    real(wp), intent(in) :: deps(6)          !! strain increment, compression positive
    real(wp), intent(inout) :: statev(:)     !! state (see hm_state)
    real(wp), intent(out) :: sig(6)          !! new stress, compression positive
    real(wp), intent(out) :: ddsdde(6, 6)    !! d sig / d deps
    integer, intent(in) :: nd                !! number of directions
    logical, intent(in) :: ready             !! rule, q, clo, chi, rdc hold md_setup's values
    real(wp), intent(inout) :: rule(nd, 10)  !! n, t1, t2, w (sphere_rule_columns) (-)
    real(wp), intent(inout) :: q(nd, 18)     !! Voigt rows pn, pt1, pt2: q(k, 6 (a - 1) + i) (-)
    real(wp), intent(out) :: dv(nd, 3)       !! (n.deps.n, t1.deps.n, t2.deps.n) of the call (-)
    real(wp), intent(out) :: z(nd, 3)        !! state (gn, gt1, gt2) (stress)
    real(wp), intent(out) :: zn(nd, 3)       !! state after the contact step (stress)
    real(wp), intent(out) :: d(nd, 3)        !! increment of the contact step (-)
    real(wp), intent(out) :: jac(nd, 5)      !! Jacobians of the contact step (contact_steps)
    real(wp), intent(out) :: jz(nd, 7)       !! d z / d dv: (j11, j21, j31, j22, j32, j23, j33)
                                             !! (j12 = j13 = 0: gn depends on dv_n only) (stress)
    real(wp), intent(out) :: jx(3, 6, nd)    !! d z / d deps through the cone fraction, where
                                             !! hasx (one direction after the other) (stress)
    real(wp), intent(out) :: jomx(6, nd)     !! d omegar / d deps likewise (-)
    real(wp), intent(out) :: om(nd)          !! relative density omegar (-)
    real(wp), intent(out) :: jom(nd)         !! d omegar / d dv_n (d / d dv_t = 0) (-)
    real(wp), intent(out) :: ef(nd)          !! exp(LAMBDA dv_n / NSUB) (-)
    real(wp), intent(out) :: ep(nd)          !! the same for the fraction outside the cone (-)
    real(wp), intent(inout) :: clo(nd), chi(nd)  !! ramp limits of cone_fraction (-)
    real(wp), intent(inout) :: rdc(nd)       !! 1/(chi - clo) (0 when the ramp is empty) (-)
    real(wp), intent(out) :: fr(nd)          !! fraction in the cone (-)
    real(wp), intent(out) :: dfdc(nd)        !! its derivative by |n.a| (-)
    real(wp), intent(out) :: sg(nd)          !! sign of n.a (-)
    integer, intent(out) :: reg(nd)          !! regime (CONTACT_*)
    integer, intent(out) :: regn(nd)         !! regime after the contact step
    integer, intent(out) :: hasx(nd)         !! 1 where jx is set

    type(contact_params) :: cp
    logical :: has, anyx
    real(wp) :: eps(6), axis(3), rm, dzdz(3, 3), dzdv(3, 3), gp(3)
    real(wp) :: mmx(3, 6), wk, nslide, nopen, ncone, ncont, c, f, df, e, a1, t, ac
    real(wp) :: lam(3), v(3, 3), av(6, 2), gf(6), qv(6, 3), dvx(3, 6), t36(3, 6), t6(6)
    real(wp) :: dl(6, 6), dvk, omk, en, et, flo, fhi, fon, fl, fd
    real(wp) :: sacc(NL, 6), dacc(NL, 36), fw(NL)
    real(wp) :: fo, g1, g2, g3, m11, m21, m31, m22, m32, m23, m33, c1, c2, c3
    integer :: m, j, k, i, ign, it1, it2, iom, kk, l, lo

    cp = contact_constants(par)
    en = cp%en
    et = cp%et
    if (.not. ready) call md_setup(par, nd, rule, q, clo, chi, rdc)
    m = microdir_substeps(par, deps)
    rm = 1.0_wp/real(m, wp)
    ign = mdir_block_start(MDB_GN, nd) - 1
    it1 = mdir_block_start(MDB_GT1, nd) - 1
    it2 = mdir_block_start(MDB_GT2, nd) - 1
    iom = mdir_block_start(MDB_OMEGA, nd) - 1

    ! the stored state
    do j = 1, 3
      !GCC$ ivdep
      do k = 1, nd
        t = 0.0_wp        ! (the sums of matmul(deps, Q), in the same order)
        do i = 1, 6
          t = t + deps(i)*q(k, 6*(j - 1) + i)
        end do
        dv(k, j) = t
      end do
    end do
    !GCC$ ivdep
    do k = 1, nd
      z(k, 1) = statev(ign + k)
      z(k, 2) = statev(it1 + k)
      z(k, 3) = statev(it2 + k)
      om(k) = statev(iom + k)
      reg(k) = stored_regime(par%mu, z(k, 1), z(k, 2), z(k, 3))
      hasx(k) = 0
      jom(k) = 0.0_wp
      fr(k) = 0.0_wp
      dfdc(k) = 0.0_wp
    end do
    jz = 0.0_wp
    if (par%lambda == 0.0_wp) then
      ef = 1.0_wp                    ! exp(0) (no fabric change)
    else
      ! (the scalar exp of the C library: gfortran would call its vector variant here, whose
      ! last bits differ)
      !GCC$ novector
      do k = 1, nd
        ef(k) = exp(par%lambda*dv(k, 1)*rm)
      end do
    end if
    axis = statev(MDS_AXIS:MDS_AXIS + 2)
    has = statev(MDS_HAS_CONE) == 1.0_wp
    if (par%theta_e <= 0.0_wp) has = .false.
    anyx = .false.

    av = 0.0_wp      ! set with the cone axis; zero keeps the compiler's flow analysis quiet
    v = 0.0_wp
    do j = 1, m
      if (par%theta_e > 0.0_wp) then
        eps = statev(MDS_EPS:MDS_EPS + 5) + real(j, wp)*rm*deps
        call sym_eigen(strain_tensor(eps), lam, v)
        has = lam(1) - lam(2) > CONE_RTOL*maxval(abs(lam)) + CONE_ATOL
        if (has) then
          axis = v(:, 1)
          ! v_i.dE.a = av(:, i-1) . deps_sub-strain (engineering shear), divided by l_1 - l_i
          call voigt_rows(v(:, 1), v(:, 2), v(:, 3), qv)
          av(:, 1) = qv(:, 2)*(real(j, wp)*rm/(lam(1) - lam(2)))
          av(:, 2) = qv(:, 3)*(real(j, wp)*rm/(lam(1) - lam(3)))
        else
          axis = 0.0_wp
        end if
      end if
      if (has) then
        ! the part of each cell in the cone (cone_fraction), the increment outside it
        !GCC$ ivdep
        do k = 1, nd
          c = 0.0_wp       ! (dot_product(n, axis), in the same order)
          c = c + rule(k, 1)*axis(1)
          c = c + rule(k, 2)*axis(2)
          c = c + rule(k, 3)*axis(3)
          sg(k) = sign(1.0_wp, c)
          ac = abs(c)
          ! cone_fraction by factors 0 and 1 (no branch): below the ramp, on it, above it
          flo = 0.5_wp + sign(0.5_wp, (clo(k) - ac) + 0.0_wp)   ! (+ 0: never -0)
          fhi = (1.0_wp - flo)*(0.5_wp + sign(0.5_wp, ac - chi(k)))
          fon = 1.0_wp - flo - fhi
          df = fon*rdc(k)
          f = fon*((ac - clo(k))*rdc(k)) + fhi
          fr(k) = f
          dfdc(k) = df
          a1 = (1.0_wp - f)*rm
          d(k, 1) = dv(k, 1)*a1
          d(k, 2) = dv(k, 2)*a1
          d(k, 3) = dv(k, 3)*a1
        end do
        ! the density factor of each direction (the exp of the fraction outside the cone
        ! where the cell straddles its boundary)
        ep = ef
        if (par%lambda /= 0.0_wp) then
          do k = 1, nd
            if (fr(k) > 0.0_wp .and. fr(k) < 1.0_wp) &
              ep(k) = exp(par%lambda*dv(k, 1)*rm*(1.0_wp - fr(k)))
          end do
        end if
      else
        fr = 0.0_wp
        dfdc = 0.0_wp
        d = dv*rm
        ep = ef
      end if

      call contact_steps(cp, nd, z, d, zn, regn, jac)

      ! the new state and its sensitivities where the direction is not extinct (fr < 1; by
      ! factors 0 and 1, exact, so that the loop has no branch):
      ! jz <- (d zn / d z) jz + a1 (d zn / d dv), written out with the zeros of both (the
      ! sums of matmul in the same order)
      !GCC$ ivdep
      do k = 1, nd
        fl = 0.5_wp - sign(0.5_wp, fr(k) - 1.0_wp)     ! 1: not extinct (fr < 1)
        fd = 1.0_wp - fl
        a1 = (1.0_wp - fr(k))*rm
        e = ep(k)
        t = 0.0_wp
        t = t + jac(k, 1)*jz(k, 1)
        t = t + jac(k, 3)*jz(k, 2)
        t = t + jac(k, 4)*jz(k, 3)
        dvk = t + a1*(jac(k, 1)*en)
        t = 0.0_wp
        t = t + jac(k, 2)*jz(k, 1)
        t = t + jac(k, 4)*jz(k, 2)
        t = t + jac(k, 5)*jz(k, 3)
        t = t + a1*(jac(k, 2)*en)
        jz(k, 1) = fl*(jz(k, 1) + a1*en) + fd*jz(k, 1)
        jz(k, 2) = fl*dvk + fd*jz(k, 2)
        jz(k, 3) = fl*t + fd*jz(k, 3)
        t = 0.0_wp
        t = t + jac(k, 3)*jz(k, 4)
        t = t + jac(k, 4)*jz(k, 5)
        dvk = t + a1*(et*jac(k, 3))
        t = 0.0_wp
        t = t + jac(k, 4)*jz(k, 4)
        t = t + jac(k, 5)*jz(k, 5)
        t = t + a1*(et*jac(k, 4))
        jz(k, 4) = fl*dvk + fd*jz(k, 4)
        jz(k, 5) = fl*t + fd*jz(k, 5)
        t = 0.0_wp
        t = t + jac(k, 3)*jz(k, 6)
        t = t + jac(k, 4)*jz(k, 7)
        dvk = t + a1*(et*jac(k, 4))
        t = 0.0_wp
        t = t + jac(k, 4)*jz(k, 6)
        t = t + jac(k, 5)*jz(k, 7)
        t = t + a1*(et*jac(k, 5))
        jz(k, 6) = fl*dvk + fd*jz(k, 6)
        jz(k, 7) = fl*t + fd*jz(k, 7)
        omk = om(k)*e
        t = e*jom(k)
        t = t + par%lambda*a1*omk
        jom(k) = fl*t + fd*jom(k)
        om(k) = fl*omk + fd*om(k)
        z(k, 1) = fl*zn(k, 1) + fd*z(k, 1)
        z(k, 2) = fl*zn(k, 2) + fd*z(k, 2)
        z(k, 3) = fl*zn(k, 3) + fd*z(k, 3)
        reg(k) = int(fl)*regn(k) + int(fd)*reg(k)
      end do

      ! sensitivities through the cone fraction (directions whose cell straddles the cone
      ! boundary now or did earlier in the call: few, one at a time)
      if (has .or. anyx) then
        do k = 1, nd
          if (.not. (fr(k) < 1.0_wp .and. (hasx(k) /= 0 .or. dfdc(k) > 0.0_wp))) cycle
          dzdz = 0.0_wp
          dzdz(1, 1) = 1.0_wp
          dzdz(2, 1) = jac(k, 1)
          dzdz(3, 1) = jac(k, 2)
          dzdz(2, 2) = jac(k, 3)
          dzdz(2, 3) = jac(k, 4)
          dzdz(3, 2) = jac(k, 4)
          dzdz(3, 3) = jac(k, 5)
          dzdv = 0.0_wp
          dzdv(1, 1) = en
          dzdv(2:3, 1) = dzdz(2:3, 1)*en
          dzdv(2:3, 2:3) = et*dzdz(2:3, 2:3)
          e = ep(k)
          if (hasx(k) /= 0) then
            t36 = matmul(dzdz, jx(:, :, k))
            jx(:, :, k) = t36
            jomx(:, k) = e*jomx(:, k)
          else
            jx(:, :, k) = 0.0_wp
            jomx(:, k) = 0.0_wp
          end if
          if (dfdc(k) > 0.0_wp) then
            ! df/d deps through the axis: dc = sg n.da, da = v2 (av1 . deps) + v3 (av2 . deps)
            gf = (dfdc(k)*sg(k))*(dot_product(rule(k, 1:3), v(:, 2))*av(:, 1) + &
                                  dot_product(rule(k, 1:3), v(:, 3))*av(:, 2))
            do i = 1, 6
              dvx(:, i) = -rm*dv(k, :)*gf(i)
            end do
            t36 = matmul(dzdv, dvx)
            jx(:, :, k) = jx(:, :, k) + t36
            hasx(k) = 1
            anyx = .true.
            jomx(:, k) = jomx(:, k) - (par%lambda*rm*dv(k, 1)*om(k))*gf
          end if
        end do
      end if
    end do

    ! Eq. 2 and its derivative: sums over the directions in NL lanes (lane l takes every NL-th
    ! direction; the lanes are added at the end), so that the loop over the directions
    ! vectorises. Direction k adds w omegar sym(g+ (x) n) and w Q M Q^T, M = d(omegar g+)/d dv
    ! = omegar D jz + g+ (x) jom, D = diag(H(gn), 1, 1) (g+ = 0 and gt = 0 when open), by
    ! factors 0 and 1 (no branch).
    sacc = 0.0_wp
    dacc = 0.0_wp
    fw = 1.0_wp
    do lo = 0, nd - 1, NL
      kk = min(lo, nd - NL)      ! the last block ends at nd; its lanes up to lo count nothing
      if (kk < lo) then
        do l = 1, NL
          fw(l) = merge(1.0_wp, 0.0_wp, kk + l > lo)
        end do
      end if
      !GCC$ ivdep
      do l = 1, NL
        k = kk + l
        wk = fw(l)*rule(k, 10)
        omk = om(k)
        fo = 0.5_wp - sign(0.5_wp, -z(k, 1))      ! 1: closed (gn > 0, or gn = +0: no force)
        g1 = fo*z(k, 1)
        g2 = fo*z(k, 2)
        g3 = fo*z(k, 3)
        m11 = fo*(omk*jz(k, 1)) + g1*jom(k)
        m21 = omk*jz(k, 2) + g2*jom(k)
        m31 = omk*jz(k, 3) + g3*jom(k)
        m22 = omk*jz(k, 4)
        m32 = omk*jz(k, 5)
        m23 = omk*jz(k, 6)
        m33 = omk*jz(k, 7)
        !GCC$ unroll 6
        do i = 1, 6
          t = q(k, i)*g1 + q(k, 6 + i)*g2 + q(k, 12 + i)*g3
          sacc(l, i) = sacc(l, i) + (wk*omk)*t
        end do
        !GCC$ unroll 6
        do i = 1, 6
          ! row i of w Q M
          c1 = wk*(q(k, i)*m11 + q(k, 6 + i)*m21 + q(k, 12 + i)*m31)
          c2 = wk*(q(k, 6 + i)*m22 + q(k, 12 + i)*m32)
          c3 = wk*(q(k, 6 + i)*m23 + q(k, 12 + i)*m33)
          !GCC$ unroll 6
          do j = 1, 6
            dacc(l, i + 6*(j - 1)) = dacc(l, i + 6*(j - 1)) + (c1*q(k, j) + c2*q(k, 6 + j) &
                                                                + c3*q(k, 12 + j))
          end do
        end do
      end do
    end do
    do i = 1, 6
      sig(i) = sum(sacc(:, i))
    end do
    do j = 1, 6
      do i = 1, 6
        dl(i, j) = sum(dacc(:, i + 6*(j - 1)))
      end do
    end do
    ! the derivatives through the cone fraction (few directions)
    if (anyx) then
      do k = 1, nd
        if (hasx(k) == 0) cycle
        wk = rule(k, 10)
        gp = z(k, :)
        if (.not. (gp(1) > 0.0_wp)) gp = 0.0_wp
        mmx = om(k)*jx(:, :, k)
        if (.not. (z(k, 1) > 0.0_wp)) mmx(1, :) = 0.0_wp
        do i = 1, 6
          mmx(:, i) = mmx(:, i) + gp*jomx(i, k)
        end do
        do j = 1, 6
          t6 = q(k, 1:6)*mmx(1, j)
          t6 = t6 + q(k, 7:12)*mmx(2, j)
          t6 = t6 + q(k, 13:18)*mmx(3, j)
          dl(:, j) = dl(:, j) + wk*t6
        end do
      end do
    end if
    ! the fractions of the state, direction by direction in the order of the rule
    nslide = 0.0_wp
    nopen = 0.0_wp
    ncone = 0.0_wp
    ncont = 0.0_wp
    do k = 1, nd
      wk = rule(k, 10)
      ncont = ncont + (wk*om(k))    ! (the product rounded first, as it always was)
      ncone = ncone + wk*fr(k)
      if (reg(k) == CONTACT_OPEN) then
        nopen = nopen + wk
      else if (reg(k) == CONTACT_SLIDE) then
        nslide = nslide + wk
      end if
    end do
    do k = 1, nd
      statev(ign + k) = z(k, 1)
      statev(it1 + k) = z(k, 2)
      statev(it2 + k) = z(k, 3)
      statev(iom + k) = om(k)
    end do

    ddsdde = dl
    statev(MDS_NCONT) = ncont
    statev(MDS_FRAC_SLIDE) = nslide
    statev(MDS_FRAC_OPEN) = nopen
    statev(MDS_NSUB) = real(m, wp)
    statev(MDS_FRAC_CONE) = ncone
    statev(MDS_EPS:MDS_EPS + 5) = statev(MDS_EPS:MDS_EPS + 5) + deps
    statev(MDS_AXIS:MDS_AXIS + 2) = axis
    statev(MDS_HAS_CONE) = merge(1.0_wp, 0.0_wp, has)

  end subroutine md_directions

  !> Per-direction state: directions, weights, force vectors g = gn+ n + gt1 t1 + gt2 t2
  !> (stress units), signed normal force (negative: gap), relative density, regime, and the
  !> fraction of each direction's cell inside the cone of the stored axis.
  pure subroutine microdir_fabric(par, statev, n, w, g, gn, omega, regime, incone)
    type(mdir_params), intent(in) :: par       !! parameters
    real(wp), intent(in) :: statev(:)        !! state
    real(wp), intent(out) :: n(:, :)         !! directions (3, ndir)
    real(wp), intent(out) :: w(:)            !! weights (ndir)
    real(wp), intent(out) :: g(:, :)         !! force vectors (3, ndir) (stress)
    real(wp), intent(out) :: gn(:)           !! signed normal force (stress)
    real(wp), intent(out) :: omega(:)        !! relative contact density (-)
    integer, intent(out) :: regime(:)        !! CONTACT_* codes
    real(wp), intent(out) :: incone(:)       !! fraction of the direction's cell in the cone
    real(wp) :: nn(3, par%ndir), t1(3, par%ndir), t2(3, par%ndir), ww(par%ndir), z(3), axis(3)
    real(wp) :: clo(par%ndir), chi(par%ndir), dfdc
    integer :: k, nd
    nd = par%ndir
    call sphere_rule(nd, nn, t1, t2, ww)
    if (par%theta_e > 0.0_wp) call cone_limits(par%theta_e, ww, clo, chi)
    n(:, 1:nd) = nn
    w(1:nd) = ww
    axis = statev(MDS_AXIS:MDS_AXIS + 2)
    do k = 1, nd
      z = [statev(mdir_block_start(MDB_GN, nd) + k - 1), statev(mdir_block_start(MDB_GT1, nd) + k - 1), &
           statev(mdir_block_start(MDB_GT2, nd) + k - 1)]
      gn(k) = z(1)
      omega(k) = statev(mdir_block_start(MDB_OMEGA, nd) + k - 1)
      regime(k) = stored_regime(par%mu, z(1), z(2), z(3))
      if (z(1) > 0.0_wp) then
        g(:, k) = z(1)*nn(:, k) + z(2)*t1(:, k) + z(3)*t2(:, k)
      else
        g(:, k) = 0.0_wp
      end if
      incone(k) = 0.0_wp
      if (statev(MDS_HAS_CONE) == 1.0_wp .and. par%theta_e > 0.0_wp) &
        call cone_fraction(abs(dot_product(nn(:, k), axis)), clo(k), chi(k), incone(k), dfdc)
    end do
  end subroutine microdir_fabric

end module mdir_physics
