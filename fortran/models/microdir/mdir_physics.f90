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
  use hm_sphere, only: sphere_rule
  use hm_substep, only: substep_count
  use hm_tensor, only: sym_eigen, strain_tensor, strain_emax, voigt_rows
  use mdir_contact, only: contact_params, contact_step, CONTACT_STICK, CONTACT_SLIDE, CONTACT_OPEN
  implicit none
  private

  real(wp), parameter :: CONE_RTOL = 1.0e-6_wp !! relative gap of the two largest principal strains
  real(wp), parameter :: CONE_ATOL = 1.0e-12_wp !! absolute gap below which there is no cone axis

  public :: microdir_init, microdir_update, microdir_substeps, microdir_fabric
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
  pure integer function stored_regime(mu, z)
    real(wp), intent(in) :: mu, z(3)
    if (.not. (z(1) > 0.0_wp)) then
      stored_regime = CONTACT_OPEN
    else if (sqrt(z(2)**2 + z(3)**2) >= mu*z(1)*(1.0_wp - 1.0e-12_wp)) then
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
    real(wp) :: ce, se, cr, sr
    integer :: k
    ce = cos(theta_e)
    se = sin(theta_e)
    do k = 1, size(w)
      cr = 1.0_wp - w(k)                  ! cos(rho_k)
      sr = sqrt(w(k)*(2.0_wp - w(k)))     ! sin(rho_k)
      clo(k) = max(ce*cr - se*sr, 0.0_wp) ! cos(min(theta_e + rho, pi/2))
      chi(k) = 1.0_wp
      if (se*cr > ce*sr) chi(k) = ce*cr + se*sr   ! cos(theta_e - rho) when theta_e > rho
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
  pure subroutine microdir_update(par, deps, statev, sig, ddsdde, status, info)
    type(mdir_params), intent(in) :: par       !! parameters
    real(wp), intent(in) :: deps(6)          !! strain increment, compression positive
    real(wp), intent(inout) :: statev(:)     !! state (see mdir_state)
    real(wp), intent(out) :: sig(6)          !! new stress, compression positive
    real(wp), intent(out) :: ddsdde(6, 6)    !! d sig / d deps
    integer, intent(out) :: status           !! HM_OK (HM_ERR_NO_CONVERGENCE: no memory)
    real(wp), intent(out) :: info(4)         !! 0 (info(4) = 1: the allocation failed)

    type(contact_params) :: cp
    real(wp) :: n(3, par%ndir), t1(3, par%ndir), t2(3, par%ndir), w(par%ndir)
    real(wp) :: z(3, par%ndir), om(par%ndir), jom(3, par%ndir)
    real(wp) :: fr(par%ndir)
    real(wp) :: dv(3, par%ndir), ef(par%ndir), clo(par%ndir), chi(par%ndir)
    ! the largest per-direction arrays (51 values a direction, 120 KiB at NDIR = 295) on the
    ! heap: the stack of a host thread stays small (one allocation is negligible beside the
    ! per-direction work of this model)
    real(wp), allocatable :: jz(:, :, :), jx(:, :, :), jomx(:, :), qa(:, :, :)
    integer :: ierr
    integer :: reg(par%ndir)
    logical :: hasx(par%ndir), has
    real(wp) :: eps(6), axis(3), rm, znew(3), dzdz(3, 3), dzdv(3, 3), gp(3), mm(3, 3)
    real(wp) :: mmx(3, 6), qm(6, 3), wk, nslide, nopen, ncone, ncont, c, sg, f, dfdc, e, a1
    real(wp) :: lam(3), v(3, 3), av(6, 2), gf(6), qv(6, 3), dvx(3, 6), t33(3, 3), t36(3, 6), t6(6)
    real(wp) :: dl(6, 6)
    integer :: nd, m, j, k, i, ign, it1, it2, iom

    info = 0.0_wp
    sig = 0.0_wp
    ddsdde = 0.0_wp
    nd = par%ndir
    allocate (jz(3, 3, nd), stat=ierr)
    if (ierr == 0) allocate (jx(3, 6, nd), stat=ierr)
    if (ierr == 0) allocate (jomx(6, nd), stat=ierr)
    if (ierr == 0) allocate (qa(6, 3, nd), stat=ierr)
    if (ierr /= 0) then
      status = HM_ERR_NO_CONVERGENCE
      info(4) = 1.0_wp
      return
    end if
    cp = contact_constants(par)
    call sphere_rule(nd, n, t1, t2, w)
    m = microdir_substeps(par, deps)
    rm = 1.0_wp/real(m, wp)
    ign = mdir_block_start(MDB_GN, nd) - 1
    it1 = mdir_block_start(MDB_GT1, nd) - 1
    it2 = mdir_block_start(MDB_GT2, nd) - 1
    iom = mdir_block_start(MDB_OMEGA, nd) - 1
    if (par%theta_e > 0.0_wp) call cone_limits(par%theta_e, w, clo, chi)

    do k = 1, nd
      call voigt_rows(n(:, k), t1(:, k), t2(:, k), qa(:, :, k))
      dv(:, k) = matmul(deps, qa(:, :, k))          ! Eq. 4: (n.deps.n, t1.deps.n, t2.deps.n)
      z(:, k) = [statev(ign + k), statev(it1 + k), statev(it2 + k)]
      om(k) = statev(iom + k)
      ef(k) = exp(par%lambda*dv(1, k)*rm)
      reg(k) = stored_regime(par%mu, z(:, k))
    end do
    jz = 0.0_wp
    jom = 0.0_wp
    jx = 0.0_wp
    jomx = 0.0_wp
    hasx = .false.
    fr = 0.0_wp
    axis = statev(MDS_AXIS:MDS_AXIS + 2)
    has = statev(MDS_HAS_CONE) == 1.0_wp
    if (par%theta_e <= 0.0_wp) has = .false.

    av = 0.0_wp      ! set with the cone axis; zero keeps the compiler's flow analysis quiet
    v = 0.0_wp
    do j = 1, m
      fr = 0.0_wp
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
      do k = 1, nd
        f = 0.0_wp
        dfdc = 0.0_wp
        if (has) then
          c = dot_product(n(:, k), axis)
          sg = sign(1.0_wp, c)
          call cone_fraction(abs(c), clo(k), chi(k), f, dfdc)
        end if
        fr(k) = f
        if (f >= 1.0_wp) cycle                       ! extinct: no increment of force or density
        call contact_step(cp, z(:, k), dv(:, k)*((1.0_wp - f)*rm), znew, reg(k), dzdz, dzdv)
        z(:, k) = znew
        e = ef(k)
        if (f > 0.0_wp) e = exp(par%lambda*dv(1, k)*rm*(1.0_wp - f))
        ! (products into local arrays first: a product of parts of the allocatable arrays
        ! would be a temporary on the heap)
        if (hasx(k)) then
          t36 = matmul(dzdz, jx(:, :, k))
          jx(:, :, k) = t36
          jomx(:, k) = e*jomx(:, k)
        end if
        if (dfdc > 0.0_wp) then
          ! df/d deps through the axis: dc = sg n.da, da = v2 (av1 . deps) + v3 (av2 . deps)
          gf = (dfdc*sg)*(dot_product(n(:, k), v(:, 2))*av(:, 1) + &
                          dot_product(n(:, k), v(:, 3))*av(:, 2))
          do i = 1, 6
            dvx(:, i) = -rm*dv(:, k)*gf(i)
          end do
          t36 = matmul(dzdv, dvx)
          jx(:, :, k) = jx(:, :, k) + t36
          hasx(k) = .true.
        end if
        a1 = (1.0_wp - f)*rm
        t33 = matmul(dzdz, jz(:, :, k))
        jz(:, :, k) = t33 + a1*dzdv
        om(k) = om(k)*e
        jom(:, k) = e*jom(:, k)
        jom(1, k) = jom(1, k) + par%lambda*a1*om(k)
        if (dfdc > 0.0_wp) jomx(:, k) = jomx(:, k) - (par%lambda*rm*dv(1, k)*om(k))*gf
      end do
    end do

    sig = 0.0_wp
    dl = 0.0_wp
    nslide = 0.0_wp
    nopen = 0.0_wp
    ncone = 0.0_wp
    ncont = 0.0_wp
    do k = 1, nd
      wk = w(k)
      gp = z(:, k)
      if (.not. (gp(1) > 0.0_wp)) gp = 0.0_wp
      ! products with the Voigt rows Q = qa(:, :, k) written out in the order of the sums of
      ! matmul (the same numbers, without the temporary matmul makes for a part of an
      ! allocatable array, and with constant sizes the compiler unrolls)
      t6 = qa(:, 1, k)*gp(1)
      t6 = t6 + qa(:, 2, k)*gp(2)
      t6 = t6 + qa(:, 3, k)*gp(3)
      sig = sig + (wk*om(k))*t6
      ! d(omegar g+)/d dv = omegar D jz + g+ (x) jom, D = diag(H(gn), 1, 1) (gt = 0 when open)
      mm = om(k)*jz(:, :, k)
      if (.not. (z(1, k) > 0.0_wp)) mm(1, :) = 0.0_wp
      do i = 1, 3
        mm(:, i) = mm(:, i) + gp*jom(i, k)
      end do
      ! qm = w Q mm, then dl + qm Q^T
      do j = 1, 3
        t6 = qa(:, 1, k)*mm(1, j)
        t6 = t6 + qa(:, 2, k)*mm(2, j)
        t6 = t6 + qa(:, 3, k)*mm(3, j)
        qm(:, j) = wk*t6
      end do
      do j = 1, 6
        t6 = qm(:, 1)*qa(j, 1, k)
        t6 = t6 + qm(:, 2)*qa(j, 2, k)
        t6 = t6 + qm(:, 3)*qa(j, 3, k)
        dl(:, j) = dl(:, j) + t6
      end do
      if (hasx(k)) then
        mmx = om(k)*jx(:, :, k)
        if (.not. (z(1, k) > 0.0_wp)) mmx(1, :) = 0.0_wp
        do i = 1, 6
          mmx(:, i) = mmx(:, i) + gp*jomx(i, k)
        end do
        do j = 1, 6
          t6 = qa(:, 1, k)*mmx(1, j)
          t6 = t6 + qa(:, 2, k)*mmx(2, j)
          t6 = t6 + qa(:, 3, k)*mmx(3, j)
          dl(:, j) = dl(:, j) + wk*t6
        end do
      end if
      ncont = ncont + wk*om(k)
      ncone = ncone + wk*fr(k)
      if (reg(k) == CONTACT_OPEN) then
        nopen = nopen + wk
      else if (reg(k) == CONTACT_SLIDE) then
        nslide = nslide + wk
      end if
      statev(ign + k) = z(1, k)
      statev(it1 + k) = z(2, k)
      statev(it2 + k) = z(3, k)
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
    status = HM_OK
  end subroutine microdir_update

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
      regime(k) = stored_regime(par%mu, z)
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
