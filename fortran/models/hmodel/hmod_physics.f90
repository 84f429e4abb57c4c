!> The H-microdirectional material (paper section 3): the loop over hexagon directions,
!> sub-increments, Love averaging (Eq. 21) and the consistent tangent, plus the initial state.
!> Internal convention: compression positive, in-plane Voigt (11, 22, 12), engineering shear.
module hmod_physics
  use hm_kinds, only: wp, pi, finite
  use, intrinsic :: iso_fortran_env, only: int64
  use hm_status, only: HM_OK, HM_ERR_NO_CONVERGENCE, HM_ERR_INADMISSIBLE_INITIAL, &
                       HM_ERR_INITIAL_STRESS
  use hmod_props, only: hmod_params, HMOD_ID, RENEW_PACKING, RENEW_LOSS_OPEN, RENEW_LOADED
  use hm_checks, only: S_INIT, S_MODEL, S_NDIR
  use hmod_state, only: HS_VOID, HS_FRAC_SLIDE, HS_FRAC_OPEN, HS_NSUB, &
                      HB_COSA, HB_SINA, HB_T1, HB_L1, HB_L2, HB_W, hmod_block_start
  use hm_circle, only: circle_directions
  use hm_substep, only: substep_count
  use hm_tensor, only: strain_emax_2d
  use hmod_hexagon, only: hex_params, hex_result, hex_solve, hex_solve_batch, hex_init, expm_small, &
                        expm_batch, REGIME_OPEN, REGIME_STICK, hex_regime, length_factors
  implicit none
  private

  integer, parameter :: CHUNK = 64         !! hexagons per batch (hex_solve_batch)
  !> columns of the renewal update's work arrays: per direction, per hexagon (renew_core)
  integer, parameter :: RW_NDIR = 20, RW_NHEX = 9

  public :: hmodel_init, hmodel_update, hmodel_update_dirs, hmodel_fabric, hmodel_substeps, &
            isotropic_ratio

  !> Running sums of the Love average and of its tangent over the directions.
  type :: love_sums
    real(wp) :: sdev(3) = 0.0_wp, s2sum = 0.0_wp, vsum = 0.0_wp, bmat(3, 3) = 0.0_wp
    real(wp) :: cvec(3) = 0.0_wp, evec(3) = 0.0_wp, a22 = 0.0_wp, vvec(3) = 0.0_wp, vt = 0.0_wp
  end type love_sums

contains

  !> The hexagon solver's constants of the parameters.
  pure function hex_constants(par) result(hp)
    type(hmod_params), intent(in) :: par   !! parameters
    type(hex_params) :: hp
    hp = hex_params(kn=par%kn, kt=par%kt, mu=par%mu, d0=par%d0, h=par%h)
  end function hex_constants

  !> Number of sub-increments for a strain increment: its largest principal magnitude
  !> over DE_SUB, rounded up (hm_substep; rotation invariant, at least 1).
  pure integer function hmodel_substeps(par, deps)
    type(hmod_params), intent(in) :: par  !! parameters
    real(wp), intent(in) :: deps(3)     !! strain increment (11, 22, gamma12)
    hmodel_substeps = substep_count(strain_emax_2d(deps), par%de_sub)
  end function hmodel_substeps


  !> T1/N1 of a hexagon with d1 = d2 under isotropic stress (closed form,
  !> docs/hmodel.md#initial-state):
  !> (sin^2 a - cos^2 a - cos(a)/2) / (2 sin a cos a + sin(a)/2).
  pure real(wp) function isotropic_ratio(alpha)
    real(wp), intent(in) :: alpha  !! opening angle (rad)
    real(wp) :: c, s
    c = cos(alpha)
    s = sin(alpha)
    isotropic_ratio = (s*s - c*c - 0.5_wp*c)/(2.0_wp*s*c + 0.5_wp*s)
  end function isotropic_ratio

  !> Initialise the hexagons so that the macroscopic stress equals sig0 (compression
  !> positive). Every hexagon gets alpha = alpha_0 and the principal stresses
  !> (n.S.n, t.S.t) of S = p I + 2 dev(sig0) [choice: the factor 2 undoes the halving of the
  !> deviator by the directional average], S corrected until the Love average (Eq. 21) matches
  !> sig0 to round-off. An isotropic sig0 gives every hexagon s1 = s2 = p, hence sigma = p I
  !> exactly for any direction set.
  pure subroutine hmodel_init(par, sig0, statev, sig, status, info)
    type(hmod_params), intent(in) :: par     !! parameters
    real(wp), intent(in) :: sig0(3)        !! target stress (11, 22, 12), compression > 0
    real(wp), intent(inout) :: statev(:)   !! state, written on success only
    real(wp), intent(out) :: sig(3)        !! stress of the initial state
    integer, intent(out) :: status         !! HM_OK or an error code
    real(wp), intent(out) :: info(4)       !! details for the message
    type(hex_params) :: hp
    real(wp) :: pn(par%ndir, 3), w(par%ndir), tk(par%ndir), l1k(par%ndir), l2k(par%ndir)
    real(wp) :: c0, s0, p, sstar(3), err(3), s1, s2, v, vsum, ssum(3), ratio, asum, perr, l1, l2
    integer :: k, it, n, ic, nh, j
    logical :: ok, side

    info = 0.0_wp
    sig = 0.0_wp
    n = par%ndir
    hp = hex_constants(par)
    p = 0.5_wp*(sig0(1) + sig0(2))
    if (.not. (p > 0.0_wp)) then
      status = HM_ERR_INITIAL_STRESS
      info(1:3) = sig0
      return
    end if
    call circle_directions(n, pn, w)
    c0 = cos(par%alpha0)
    s0 = sin(par%alpha0)
    sstar = [p + 2.0_wp*(sig0(1) - p), p + 2.0_wp*(sig0(2) - p), 2.0_wp*sig0(3)]
    do it = 1, 30
      ssum = 0.0_wp
      vsum = 0.0_wp
      asum = 0.0_wp
      do k = 1, n
        s1 = pn(k, 1)*sstar(1) + pn(k, 2)*sstar(2) + 2.0_wp*pn(k, 3)*sstar(3)
        s2 = sstar(1) + sstar(2) - s1
        call hex_init(hp, c0, s0, s1, s2, tk(k), l1k(k), l2k(k), ok, ratio, side)
        if (.not. ok .and. ratio < 0.0_wp) then
          status = HM_ERR_INITIAL_STRESS
          info = [sig0(1), sig0(2), sig0(3), -1.0_wp]
          return
        else if (.not. ok) then
          status = HM_ERR_INADMISSIBLE_INITIAL
          info = [real(k, wp), 180.0_wp*real(k - 1, wp)/real(n, wp), ratio, par%mu]
          ! refused for a tensile side force (hmod_hexagon: the side-force limit): -tan(alpha_0)
          if (side) info(4) = -s0/c0
          return
        end if
        ! v and the principal stresses of hexagon k (Eqs 22-23 hold by construction)
        v = 0.5_wp*hp%h*l2k(k)*(2.0_wp*l1k(k) - 2.0_wp*(0.5_wp*l2k(k)/s0)*c0)
        ssum = ssum + w(k)*v*((s1 - s2)*pn(k, :) + [s2, s2, 0.0_wp])
        vsum = vsum + w(k)*v
        asum = asum + w(k)*v/hp%h
      end do
      sig = ssum/vsum
      err = sig0 - sig
      if (maxval(abs(err)) <= 4.0_wp*epsilon(1.0_wp)*p) exit
      if (it == 30 .and. maxval(abs(err)) > 1.0e-10_wp*p) then
        ! the correction of the hexagon stresses did not converge (see INITIAL_STRESS)
        status = HM_ERR_INITIAL_STRESS
        info = [sig0(1), sig0(2), sig0(3), -1.0_wp]
        return
      end if
      perr = 0.5_wp*(err(1) + err(2))
      sstar = sstar + [perr + 2.0_wp*(err(1) - perr), perr + 2.0_wp*(err(2) - perr), 2.0_wp*err(3)]
    end do

    statev(S_INIT) = 1.0_wp
    statev(S_MODEL) = real(HMOD_ID, wp)
    statev(S_NDIR) = real(n, wp)
    statev(HS_VOID) = asum/(2.0_wp*pi*par%rg**2) - 1.0_wp
    statev(HS_FRAC_SLIDE) = 0.0_wp
    statev(HS_FRAC_OPEN) = 0.0_wp
    statev(HS_NSUB) = 0.0_wp
    ! blocks of n*ncoh hexagons; cohort 1 (the first n of each block) is the initial population
    nh = n*par%ncoh
    ic = hmod_block_start(HB_COSA, nh) - 1
    statev(ic + 1:ic + n) = c0
    ic = hmod_block_start(HB_SINA, nh) - 1
    statev(ic + 1:ic + n) = s0
    ic = hmod_block_start(HB_T1, nh) - 1
    statev(ic + 1:ic + n) = tk
    ic = hmod_block_start(HB_L1, nh) - 1
    statev(ic + 1:ic + n) = l1k
    ic = hmod_block_start(HB_L2, nh) - 1
    statev(ic + 1:ic + n) = l2k
    if (par%ncoh > 1) then
      ! the other cohorts are empty (weight 0) and hold a sound hexagon: the virgin one
      ! (alpha_0, both contacts just touching), so that the STATEV invariants hold
      call birth_hexagon(par, c0, s0, l1, l2)
      do j = 2, par%ncoh
        statev(hmod_block_start(HB_COSA, nh) + (j - 1)*n:hmod_block_start(HB_COSA, nh) + j*n - 1) = c0
        statev(hmod_block_start(HB_SINA, nh) + (j - 1)*n:hmod_block_start(HB_SINA, nh) + j*n - 1) = s0
        statev(hmod_block_start(HB_T1, nh) + (j - 1)*n:hmod_block_start(HB_T1, nh) + j*n - 1) = 0.0_wp
        statev(hmod_block_start(HB_L1, nh) + (j - 1)*n:hmod_block_start(HB_L1, nh) + j*n - 1) = l1
        statev(hmod_block_start(HB_L2, nh) + (j - 1)*n:hmod_block_start(HB_L2, nh) + j*n - 1) = l2
      end do
      ic = hmod_block_start(HB_W, nh) - 1
      statev(ic + 1:ic + n) = 1.0_wp
      statev(ic + n + 1:ic + nh) = 0.0_wp
    end if
    status = HM_OK
  end subroutine hmodel_init

  !> Update stress and state for a strain increment and return the consistent tangent.
  !>
  !> Kinematic localisation (Eqs 9-10) integrated exactly along the increment:
  !> l1 <- l1 exp(-n.deps.n), l2 <- l2 exp(-t.deps.t), so that the hexagon lengths depend only
  !> on the total strain, whatever the increments. The increment is split into NSUB equal
  !> sub-increments (see hmodel_substeps); every hexagon is solved at the end of each (hex_solve)
  !> and the sensitivities of its state are carried through them, so DDSDDE is the exact
  !> derivative of the update performed. Stress: Love average over directions (Eq. 21),
  !> sigma = sum_k w_k (v s1 n n + v s2 t t)_k / sum_k w_k v_k.
  !> On failure (a hexagon solve that fails, or a non-finite result) statev is left untouched:
  !> the new state is written only at the very end.
  pure subroutine hmodel_update(par, deps, statev, sig, ddsdde, status, info, sig_old)
    type(hmod_params), intent(in) :: par       !! parameters
    real(wp), intent(in) :: deps(3)          !! strain increment (11, 22, gamma12), compression > 0
    real(wp), intent(inout) :: statev(:)     !! state (header and blocks, see hmod_state)
    real(wp), intent(out) :: sig(3)          !! new stress (11, 22, 12), compression > 0
    real(wp), intent(out) :: ddsdde(3, 3)    !! d sig / d deps
    integer, intent(out) :: status           !! HM_OK or HM_ERR_NO_CONVERGENCE
    real(wp), intent(out) :: info(4)         !! failing direction for the message
    !> stress at the start of the increment (11, 22, 12), compression > 0: read by the loaded
    !> births only (RENEW_LOADED)
    real(wp), intent(in) :: sig_old(3)
    real(wp) :: pn(par%ndir, 3), w(par%ndir)

    if (par%ncoh > 1) then
      call hmodel_update_renew(par, deps, statev, sig, ddsdde, status, info, sig_old)
      return
    end if
    call circle_directions(par%ndir, pn, w)
    call hmodel_update_dirs(par, pn, w, deps, statev, sig, ddsdde, status, info)
  end subroutine hmodel_update

  !> hmodel_update without renewal (NCOH = 1) on a direction set given by the caller: that of
  !> hm_circle:circle_directions for par%ndir (a batch of points computes it once).
  pure subroutine hmodel_update_dirs(par, pn, w, deps, statev, sig, ddsdde, status, info)
    type(hmod_params), intent(in) :: par       !! parameters (ncoh = 1)
    real(wp), intent(in) :: pn(par%ndir, 3)  !! circle_directions: Voigt vectors of n (x) n (-)
    real(wp), intent(in) :: w(par%ndir)      !! circle_directions: weights (-)
    real(wp), intent(in) :: deps(3)          !! strain increment (11, 22, gamma12), compression > 0
    real(wp), intent(inout) :: statev(:)     !! state (header and blocks, see hmod_state)
    real(wp), intent(out) :: sig(3)          !! new stress (11, 22, 12), compression > 0
    real(wp), intent(out) :: ddsdde(3, 3)    !! d sig / d deps
    integer, intent(out) :: status           !! HM_OK or HM_ERR_NO_CONVERGENCE
    real(wp), intent(out) :: info(4)         !! failing direction for the message

    type(hex_params) :: hp
    type(hex_result) :: r
    ! the new state is kept apart until the update is known to be finite (then committed);
    ! everything else lives per batch of CHUNK hexagons, so that the stack does not grow
    ! with more than these five blocks
    real(wp) :: cn(par%ndir), sn(par%ndir), tn(par%ndir), l1n(par%ndir), l2n(par%ndir)
    real(wp) :: rm, tr, en, et, e1, e2, c, s, t, l1, l2, fix
    real(wp) :: ben(CHUNK), bet(CHUNK), bc(CHUNK), bs(CHUNK)
    real(wp) :: bds1(2, CHUNK), bds2(2, CHUNK), bdv(2, CHUNK)
    real(wp) :: bs1(CHUNK), bs2(CHUNK), bv(CHUNK)
    ! d(v s1, v s2, v)/d(en, et) of each hexagon, one array per derivative (love_chunk)
    real(wp) :: a1e(CHUNK), a1t(CHUNK), a2e(CHUNK), a2t(CHUNK), ave(CHUNK), avt(CHUNK)
    integer :: breg(CHUNK), k0, nk
    real(wp) :: zin(4, 2), a1(2), a2(2), av(2)
    type(love_sums) :: acc
    real(wp) :: asum, zs(9), zt(13), rv, chk, chk4(4)
    integer :: nslide, nopen
    integer :: n, m, k, i, ic, is, it, il1, il2
    logical :: ok

    info = 0.0_wp
    sig = 0.0_wp
    ddsdde = 0.0_wp
    n = par%ndir
    hp = hex_constants(par)
    m = hmodel_substeps(par, deps)
    rm = 1.0_wp/real(m, wp)
    tr = deps(1) + deps(2)
    ic = hmod_block_start(HB_COSA, n) - 1
    is = hmod_block_start(HB_SINA, n) - 1
    it = hmod_block_start(HB_T1, n) - 1
    il1 = hmod_block_start(HB_L1, n) - 1
    il2 = hmod_block_start(HB_L2, n) - 1
    nslide = 0
    nopen = 0
    ! running sums of the Love average and its tangent (love_chunk), in direction order
    zs = 0.0_wp
    zt = 0.0_wp

    if (m == 1) then
      ! one sub-increment (the common case): hexagons solved in batches (hex_solve_batch)
      do k0 = 1, n, CHUNK
        nk = min(CHUNK, n - k0 + 1)
        do i = 1, nk
          k = k0 + i - 1
          ben(i) = pn(k, 1)*deps(1) + pn(k, 2)*deps(2) + pn(k, 3)*deps(3)   ! n.deps.n
          bet(i) = tr - ben(i)                                                ! t.deps.t
        end do
        call hex_solve_batch(hp, nk, ben, bet, statev(il1 + k0:il1 + k0 + nk - 1), &
                             statev(il2 + k0:il2 + k0 + nk - 1), statev(ic + k0:ic + k0 + nk - 1), &
                             statev(is + k0:is + k0 + nk - 1), statev(it + k0:it + k0 + nk - 1), &
                             l1n(k0:k0 + nk - 1), l2n(k0:k0 + nk - 1), bc, bs, tn(k0:k0 + nk - 1), &
                             breg, bs1, bs2, bv, bds1, bds2, bdv, ok)
        if (.not. ok) then
          do i = 1, nk
            if (breg(i) == -99) exit
          end do
          status = HM_ERR_NO_CONVERGENCE
          info(1) = real(k0 + i - 1, wp)
          info(2) = 180.0_wp*real(k0 + i - 2, wp)/real(n, wp)
          return
        end if
        do i = 1, nk
          k = k0 + i - 1
          fix = 1.5_wp - 0.5_wp*(bc(i)*bc(i) + bs(i)*bs(i))
          cn(k) = bc(i)*fix
          sn(k) = bs(i)*fix
          nopen = nopen + merge(1, 0, breg(i) == REGIME_OPEN)
          nslide = nslide + abs(merge(breg(i), 0, breg(i) /= REGIME_OPEN))
          ! d/d(en, et) = d/d(l1, l2) times (-l1, -l2)
          a1e(i) = -bds1(1, i)*l1n(k)
          a1t(i) = -bds1(2, i)*l2n(k)
          a2e(i) = -bds2(1, i)*l1n(k)
          a2t(i) = -bds2(2, i)*l2n(k)
          ave(i) = -bdv(1, i)*l1n(k)
          avt(i) = -bdv(2, i)*l2n(k)
        end do
        call love_chunk(zs, zt, nk, w(k0:k0 + nk - 1), pn(k0:k0 + nk - 1, 1), &
                        pn(k0:k0 + nk - 1, 2), pn(k0:k0 + nk - 1, 3), bs1, bs2, bv, a1e, a1t, &
                        a2e, a2t, ave, avt)
      end do
    else
      do k0 = 1, n, CHUNK
      nk = min(CHUNK, n - k0 + 1)
      do k = k0, k0 + nk - 1
        en = pn(k, 1)*deps(1) + pn(k, 2)*deps(2) + pn(k, 3)*deps(3)   ! n.deps.n
        et = tr - en                                                  ! t.deps.t
        e1 = expm_small(-en*rm)
        e2 = expm_small(-et*rm)
        c = statev(ic + k)
        s = statev(is + k)
        t = statev(it + k)
        l1 = statev(il1 + k)
        l2 = statev(il2 + k)
        call hex_chain(hp, m, rm, e1, e2, l1, l2, c, s, t, r, zin, ok)
        if (.not. ok) then
          status = HM_ERR_NO_CONVERGENCE
          info(1) = real(k, wp)
          info(2) = 180.0_wp*real(k - 1, wp)/real(n, wp)
          return
        end if
        ! derivatives of the Love moments and volume with respect to (en, et)
        do i = 1, 2
          a1(i) = dot_product(r%ds1, zin(:, i))
          a2(i) = dot_product(r%ds2, zin(:, i))
          av(i) = dot_product(r%dv, zin(:, i))
        end do
        ! keep cos^2 + sin^2 = 1 to round-off over long histories
        fix = 1.5_wp - 0.5_wp*(r%c*r%c + r%s*r%s)
        cn(k) = r%c*fix
        sn(k) = r%s*fix
        tn(k) = r%t
        l1n(k) = l1
        l2n(k) = l2
        if (r%regime == REGIME_OPEN) then
          nopen = nopen + 1
        else if (r%regime /= REGIME_STICK) then
          nslide = nslide + 1
        end if
        i = k - k0 + 1
        bs1(i) = r%s1
        bs2(i) = r%s2
        bv(i) = r%v
        a1e(i) = a1(1)
        a1t(i) = a1(2)
        a2e(i) = a2(1)
        a2t(i) = a2(2)
        ave(i) = av(1)
        avt(i) = av(2)
      end do
      call love_chunk(zs, zt, nk, w(k0:k0 + nk - 1), pn(k0:k0 + nk - 1, 1), &
                      pn(k0:k0 + nk - 1, 2), pn(k0:k0 + nk - 1, 3), bs1, bs2, bv, a1e, a1t, &
                      a2e, a2t, ave, avt)
      end do
    end if

    acc%sdev = zs(1:3)
    acc%s2sum = zs(4)
    acc%vsum = zs(5)
    acc%vvec = zs(6:8)
    acc%vt = zs(9)
    acc%bmat(1, 1) = zt(1)
    acc%bmat(2, 1) = zt(2)
    acc%bmat(3, 1) = zt(3)
    acc%bmat(2, 2) = zt(4)
    acc%bmat(3, 2) = zt(5)
    acc%bmat(3, 3) = zt(6)
    acc%cvec = zt(7:9)
    acc%evec = zt(10:12)
    acc%a22 = zt(13)
    acc%bmat(1, 2) = acc%bmat(2, 1)
    acc%bmat(1, 3) = acc%bmat(3, 1)
    acc%bmat(2, 3) = acc%bmat(3, 2)
    rv = 1.0_wp/acc%vsum
    sig = (acc%sdev + [acc%s2sum, acc%s2sum, 0.0_wp])*rv
    asum = acc%vsum/hp%h
    ! D = (dS - sig (x) dV) / V, with dS = B + c (x) I + I (x) e + acc%a22 I (x) I, dV = acc%vvec + acc%vt I
    do i = 1, 3
      ddsdde(:, i) = acc%bmat(:, i) + acc%evec(i)*[1.0_wp, 1.0_wp, 0.0_wp] - sig*acc%vvec(i)
    end do
    do i = 1, 2
      ddsdde(:, i) = ddsdde(:, i) + acc%cvec + acc%a22*[1.0_wp, 1.0_wp, 0.0_wp] - sig*acc%vt
    end do
    ddsdde = ddsdde*rv

    ! Commit only a finite update: one sum over the new state (a sum of finite numbers of
    ! this size is finite; NaN and Inf propagate), the stress, the tangent and the volume.
    ! (four independent partial sums, so that the loop vectorises; a count in the loop that
    ! makes the state measured 1.4 % of a call, this pass 0.5 %)
    !<check-cost> without: chk = asum
    chk4 = 0.0_wp
    do k = 1, n - 3, 4
      chk4 = chk4 + ((cn(k:k + 3) + sn(k:k + 3)) + (tn(k:k + 3) + l1n(k:k + 3) + l2n(k:k + 3)))
    end do
    do k = 4*(n/4) + 1, n
      chk4(1) = chk4(1) + ((cn(k) + sn(k)) + (tn(k) + l1n(k) + l2n(k)))
    end do
    chk = asum + sum(sig) + sum(ddsdde) + ((chk4(1) + chk4(2)) + (chk4(3) + chk4(4)))
    !</check-cost>
    ! (finite() written out: it is not inlined across modules)
    if (.not. (abs(chk) <= huge(chk) .and. acc%vsum > 0.0_wp)) then
      status = HM_ERR_NO_CONVERGENCE
      info = 0.0_wp
      sig = 0.0_wp
      ddsdde = 0.0_wp
      return
    end if

    statev(ic + 1:ic + n) = cn
    statev(is + 1:is + n) = sn
    statev(it + 1:it + n) = tn
    statev(il1 + 1:il1 + n) = l1n
    statev(il2 + 1:il2 + n) = l2n
    statev(HS_VOID) = asum/(2.0_wp*pi*par%rg**2) - 1.0_wp
    statev(HS_FRAC_SLIDE) = real(nslide, wp)/real(n, wp)
    statev(HS_FRAC_OPEN) = real(nopen, wp)/real(n, wp)
    statev(HS_NSUB) = real(m, wp)
    status = HM_OK

  end subroutine hmodel_update_dirs

  !> The hexagon of a birth: opening angle alpha (cos c, sin s), both contacts just touching
  !> (d1 = d2 = 2 rg, no force, T1 = 0): l1 = d2 + 2 d1 cos(alpha), l2 = 2 d1 sin(alpha)
  !> (Eqs 15-16).
  pure subroutine birth_hexagon(par, c, s, l1, l2)
    type(hmod_params), intent(in) :: par  !! parameters
    real(wp), intent(in) :: c, s        !! cos, sin of the birth angle (-)
    real(wp), intent(out) :: l1, l2     !! its length and width (length)
    l1 = par%d0*(1.0_wp + 2.0_wp*c)
    l2 = 2.0_wp*par%d0*s
  end subroutine birth_hexagon

  !> Update with hexagon renewal (LAMBDA_H > 0, docs/critical_state.md). Along each direction
  !> the number of hexagons follows d omega/omega = LAMBDA_H deps_nn, integrated exactly over
  !> the increment [choice: exponential, so that the weights depend on the total strain of a
  !> monotonic path only, whatever the increments]:
  !> - deps_nn < 0 (dilative): the weight Omega (1 - exp(LAMBDA_H deps_nn)) is lost, by
  !>   default the same fraction from every cohort [choice: the prototype's, hexagons are lost
  !>   whatever their state], with RENEW_LOSS_OPEN from the open cohorts first (loss_fractions);
  !> - deps_nn > 0 (contractive): the cohorts keep their weight and new hexagons of weight
  !>   Omega (exp(LAMBDA_H deps_nn) - 1) are born at the end of the increment (Omega: the
  !>   direction's total weight), both contacts just touching, T1 = 0, at the opening angle
  !>   of birth_angle (ALPHA_BIRTH, or from a void ratio when ALPHA_BIRTH = 0: that of the
  !>   hexagons carrying force, or with RENEW_PACKING that of the packing, STATEV 4); with
  !>   RENEW_LOADED instead in equilibrium with the mean stress of sig_old (loaded_birth).
  !> Every cohort is solved as the paper model's hexagons (Eqs 9-20, sub-increments and
  !> sensitivities as in hmodel_update). Stress: the Love average (Eq. 21) with weights
  !> w_k W_ck, the new hexagons included (they add volume, and no force unless loaded). The
  !> tangent includes the derivatives of the weights with respect to deps_nn. The birth then
  !> enters the stored state by the merge rule (merge_listed; after the stress: the stress and
  !> tangent returned are those of the unmerged population [choice: the merge moves the Love
  !> sum by O(increment), see docs/critical_state.md#cohorts]).
  pure subroutine hmodel_update_renew(par, deps, statev, sig, ddsdde, status, info, sig_old)
    type(hmod_params), intent(in) :: par       !! parameters
    real(wp), intent(in) :: deps(3)          !! strain increment (11, 22, gamma12), compression > 0
    real(wp), intent(inout) :: statev(:)     !! state (header and blocks, see hmod_state)
    real(wp), intent(out) :: sig(3)          !! new stress (11, 22, 12), compression > 0
    real(wp), intent(out) :: ddsdde(3, 3)    !! d sig / d deps
    integer, intent(out) :: status           !! HM_OK or HM_ERR_NO_CONVERGENCE
    real(wp), intent(out) :: info(4)         !! failing direction for the message
    real(wp), intent(in) :: sig_old(3)       !! stress at the start of the increment
    ! the per-direction and per-hexagon work arrays on the heap [choice: 3 NDIR hexagons of
    ! them would need about 0.3 KiB of stack per direction, docs/contract.md], in one
    ! allocation: RW_NDIR columns of NDIR, then RW_NHEX columns of NDIR NCOH
    real(wp), allocatable :: wr(:)
    integer :: n, nh, ierr, i0
    n = par%ndir
    nh = n*par%ncoh
    allocate (wr(n*RW_NDIR + nh*RW_NHEX), stat=ierr)
    if (ierr /= 0) then
      info = 0.0_wp
      info(4) = 1.0_wp
      sig = 0.0_wp
      ddsdde = 0.0_wp
      status = HM_ERR_NO_CONVERGENCE
      return
    end if
    i0 = n*RW_NDIR
    call renew_core(par, deps, statev, sig, ddsdde, status, info, wr(1:3*n), wr(3*n + 1:4*n), &
                    wr(i0 + 1:i0 + nh), wr(i0 + nh + 1:i0 + 2*nh), wr(i0 + 2*nh + 1:i0 + 3*nh), &
                    wr(i0 + 3*nh + 1:i0 + 4*nh), wr(i0 + 4*nh + 1:i0 + 5*nh), &
                    wr(i0 + 5*nh + 1:i0 + 6*nh), wr(i0 + 8*nh + 1:i0 + 9*nh), &
                    wr(4*n + 1:5*n), wr(5*n + 1:6*n), wr(6*n + 1:7*n), wr(7*n + 1:8*n), &
                    wr(8*n + 1:9*n), wr(i0 + 6*nh + 1:i0 + 7*nh), wr(i0 + 7*nh + 1:i0 + 8*nh), &
                    wr(9*n + 1:10*n), wr(10*n + 1:11*n), wr(11*n + 1:12*n), wr(12*n + 1:13*n), &
                    wr(13*n + 1:14*n), wr(14*n + 1:15*n), wr(15*n + 1:16*n), &
                    wr(16*n + 1:17*n), wr(17*n + 1:18*n), wr(18*n + 1:19*n), &
                    wr(19*n + 1:20*n), size(statev), sig_old)
  end subroutine hmodel_update_renew

  !> The body of hmodel_update_renew, on the work arrays it allocates (explicit shapes: the
  !> code is that of automatic arrays).
  pure subroutine renew_core(par, deps, statev, sig, ddsdde, status, info, pn, w, cn, sn, tn, &
                             l1n, l2n, wn, opn, enk, etk, ek, gk, wb, fh, gh, q1, q2, qv, q1e, &
                             q1t, q2e, q2t, qve, qvt, e1k, e2k, ns, sig_old)
    type(hmod_params), intent(in) :: par       !! parameters
    real(wp), intent(in) :: deps(3)          !! strain increment (11, 22, gamma12), compression > 0
    integer, intent(in) :: ns                !! size of statev
    ! (explicit shape: unit stride in every access; the caller's STATEV is contiguous, so it
    ! is passed as it lies)
    real(wp), intent(inout) :: statev(ns)    !! state (header and blocks, see hmod_state)
    real(wp), intent(out) :: sig(3)          !! new stress (11, 22, 12), compression > 0
    real(wp), intent(out) :: ddsdde(3, 3)    !! d sig / d deps
    integer, intent(out) :: status           !! HM_OK or HM_ERR_NO_CONVERGENCE
    real(wp), intent(out) :: info(4)         !! failing direction for the message
    ! work arrays (scratch: their values on entry are not used)
    real(wp), intent(inout) :: pn(par%ndir, 3)       !! n (x) n per direction, Voigt (-)
    real(wp), intent(inout) :: w(par%ndir)           !! direction weights (-)
    ! the new state per hexagon: cos, sin of the angle, T1, l1, l2, weight; open or not
    real(wp), intent(inout) :: cn(par%ndir*par%ncoh)   !! cos(alpha) (-)
    real(wp), intent(inout) :: sn(par%ndir*par%ncoh)   !! sin(alpha) (-)
    real(wp), intent(inout) :: tn(par%ndir*par%ncoh)   !! T1 (force)
    real(wp), intent(inout) :: l1n(par%ndir*par%ncoh)  !! l1 (length)
    real(wp), intent(inout) :: l2n(par%ndir*par%ncoh)  !! l2 (length)
    real(wp), intent(inout) :: wn(par%ndir*par%ncoh)   !! cohort weight (-)
    real(wp), intent(inout) :: opn(par%ndir*par%ncoh)  !! 1 where open after the increment, else 0
    ! per direction: n.deps.n, t.deps.t, the weight factor exp(LAMBDA_H deps_nn), LAMBDA_H
    ! where dilative, the births' weight
    real(wp), intent(inout) :: enk(par%ndir)           !! n.deps.n (-)
    real(wp), intent(inout) :: etk(par%ndir)           !! t.deps.t (-)
    real(wp), intent(inout) :: ek(par%ndir)            !! exp(LAMBDA_H n.deps.n) (-)
    real(wp), intent(inout) :: gk(par%ndir)            !! LAMBDA_H where dilative, else 0 (-)
    real(wp), intent(inout) :: wb(par%ndir)            !! weight of the births (-)
    ! per hexagon: its survival factor over the increment and d log(factor)/d en
    real(wp), intent(inout) :: fh(par%ndir*par%ncoh)   !! survival factor (-)
    real(wp), intent(inout) :: gh(par%ndir*par%ncoh)   !! d log(fh)/d en (-)
    ! per direction: the Love terms of all its cohorts, weighted by W' (v s1, v s2, v and
    ! their d/d(en, et))
    real(wp), intent(inout) :: q1(par%ndir), q1e(par%ndir), q1t(par%ndir)  !! v s1 and d/d(en, et)
    real(wp), intent(inout) :: q2(par%ndir), q2e(par%ndir), q2t(par%ndir)  !! v s2 and d/d(en, et)
    real(wp), intent(inout) :: qv(par%ndir), qve(par%ndir), qvt(par%ndir)  !! v and d/d(en, et)
    ! per direction: the length factors of the step (hex_solve_batch's, once for all cohorts)
    real(wp), intent(inout) :: e1k(par%ndir), e2k(par%ndir)  !! exp(-en), exp(-et) (-)
    real(wp), intent(in) :: sig_old(3)       !! stress at the start of the increment
    ! the loaded births (RENEW_LOADED): mean stress, T1, l1, l2, v of the birth
    real(wp) :: pb, tbl, l1bl, l2bl, vbl, tb, vpb
    logical :: loaded

    type(hex_params) :: hp
    type(hex_result) :: r
    ! n.deps.n and t.deps.t of a batch that crosses a cohort boundary
    real(wp) :: ben(CHUNK), bet(CHUNK), be1(CHUNK), be2(CHUNK)
    real(wp) :: rm, tr, c, s, t, l1, l2, fix, g, x, wsum, wbsum, fs, fo
    real(wp) :: bs1(CHUNK), bs2(CHUNK), bv(CHUNK), ml1(CHUNK), ml2(CHUNK)
    real(wp) :: bw(max(CHUNK, par%ndir))
    real(wp) :: bc(CHUNK), bsn(CHUNK), bds1(2, CHUNK), bds2(2, CHUNK), bdv(2, CHUNK)
    integer :: breg(CHUNK), fl(par%ndir*par%ncoh + 1), nw, kg
    integer(int64) :: bits(par%ndir*par%ncoh/64 + 2), bacc
    real(wp) :: zin(4, 2)
    real(wp) :: cb, sb, l1b, l2b, vb, om, eb
    type(love_sums) :: acc
    real(wp) :: asum, zs(9), zt(13), rv, chk, chk4(4)
    integer :: n, nc, nh, m, k, j, i, ic, is, it, il1, il2, iw, k0, nk, coh, h, hk, ho, kr, kb
    integer :: ia, ib, nm, nb, hf
    logical :: lossopen
    logical :: ok

    info = 0.0_wp
    sig = 0.0_wp
    ddsdde = 0.0_wp
    n = par%ndir
    nc = par%ncoh
    nh = n*nc
    hp = hex_constants(par)
    call circle_directions(n, pn, w)
    m = hmodel_substeps(par, deps)
    rm = 1.0_wp/real(m, wp)
    tr = deps(1) + deps(2)
    ic = hmod_block_start(HB_COSA, nh) - 1
    is = hmod_block_start(HB_SINA, nh) - 1
    it = hmod_block_start(HB_T1, nh) - 1
    il1 = hmod_block_start(HB_L1, nh) - 1
    il2 = hmod_block_start(HB_L2, nh) - 1
    iw = hmod_block_start(HB_W, nh) - 1
    zs = 0.0_wp
    zt = 0.0_wp
    wsum = 0.0_wp
    fs = 0.0_wp
    fo = 0.0_wp
    ! per direction, once: n.deps.n, the weight factor ek = exp(LAMBDA_H deps_nn) (survival
    ! of the cohorts where deps_nn < 0, births where deps_nn > 0) and gk = d log(survival)/d en
    ! (one vectorised call: expm_batch(0) = 1 exactly, as expm_small)
    do k = 1, n
      enk(k) = pn(k, 1)*deps(1) + pn(k, 2)*deps(2) + pn(k, 3)*deps(3)
      etk(k) = tr - enk(k)
      gk(k) = merge(par%lambda_h, 0.0_wp, enk(k) < 0.0_wp)
      wb(k) = par%lambda_h*enk(k)
    end do
    call expm_batch(n, wb, ek)
    if (m == 1) call length_factors(n, enk, etk, e1k, e2k)
    ! survival factor fh of every hexagon over the increment and gh = d log(fh)/d en
    call loss_fractions(par, statev, enk, ek, gk, fh, gh)
    lossopen = iand(par%renew_rule, RENEW_LOSS_OPEN) /= 0
    ! the birth angle is one per call (it depends on the state at the start of the increment)
    eb = 0.0_wp
    if (iand(par%renew_rule, RENEW_PACKING) /= 0) then
      eb = statev(HS_VOID)
    else if (par%alpha_birth == 0.0_wp) then
      eb = closed_void_ratio(par, statev, w)
    end if
    call birth_angle(par, eb, cb, sb)
    ! with RENEW_LOADED the births carry the mean stress of the start of the increment (its
    ! angle replaces cb, sb; where loaded_birth finds none, the births just touch)
    loaded = .false.
    pb = 0.5_wp*(sig_old(1) + sig_old(2))
    tbl = 0.0_wp
    l1bl = 0.0_wp
    l2bl = 0.0_wp
    vbl = 0.0_wp
    if (iand(par%renew_rule, RENEW_LOADED) /= 0) then
      call loaded_birth(par, hp, pb, eb, cb, sb, tbl, l1bl, l2bl, vbl, loaded)
    end if

    ! The hexagons with weight, solved in place (no packing) on the runs of consecutive
    ! hexagons with weight in the state's order (cohort by cohort, direction by direction): a
    ! run may cross from one cohort into the next (the renewed cohorts fill the arcs of
    ! contractive directions, which meet across the cohort boundary at theta = 0 deg) [choice:
    ! fewer, longer batches; the batch solves each hexagon on its own, so this changes
    ! nothing in the results]. Their Love terms, with the new cohort weight W' folded in, summed
    ! per direction (q*), in cohort order, so that one Love pass over the directions takes every
    ! cohort and the births [choice: the Love sums are linear in the hexagon terms; this
    ! changes their rounding only]. Empty hexagons (W = 0) are not solved: they keep their
    ! state (copied above) and add nothing.
    q1 = 0.0_wp; q2 = 0.0_wp; qv = 0.0_wp; q1e = 0.0_wp; q1t = 0.0_wp
    q2e = 0.0_wp; q2t = 0.0_wp; qve = 0.0_wp; qvt = 0.0_wp
    ! the runs: one bit per hexagon with weight, 64 to a word, then the runs and the gaps
    ! between them found a word at a time (next_bit) [choice: the scan one hexagon at a time
    ! took 2.5 k instructions a call at 10 % axial strain]. The gaps (empty hexagons) keep
    ! their state and are open; the hexagons of the runs get theirs below.
    do h = 1, nh
      fl(h) = merge(1, 0, statev(iw + h) > 0.0_wp)
    end do
    nw = (nh + 63)/64
    do j = 1, nw
      ib = (j - 1)*64
      bacc = 0_int64
      do i = 1, min(64, nh - ib)
        bacc = ior(bacc, shiftl(int(fl(ib + i), int64), i - 1))
      end do
      bits(j) = bacc
    end do
    bits(nw + 1) = 0_int64
    kg = 1
    do
      kr = min(next_bit(bits, kg, .true.), nh + 1)
      if (kr > kg) then
        cn(kg:kr - 1) = statev(ic + kg:ic + kr - 1)
        sn(kg:kr - 1) = statev(is + kg:is + kr - 1)
        tn(kg:kr - 1) = statev(it + kg:it + kr - 1)
        l1n(kg:kr - 1) = statev(il1 + kg:il1 + kr - 1)
        l2n(kg:kr - 1) = statev(il2 + kg:il2 + kr - 1)
        wn(kg:kr - 1) = statev(iw + kg:iw + kr - 1)
        opn(kg:kr - 1) = 1.0_wp
      end if
      if (kr > nh) exit
      kb = next_bit(bits, kr, .false.) - 1
      do h = kr, kb, CHUNK
        nk = min(CHUNK, kb - h + 1)
        ! the strains of the batch's directions: a slice of enk, etk, or (a batch that crosses
        ! into the next cohort) gathered cohort by cohort
        k0 = mod(h - 1, n) + 1
        ia = 0
        if (k0 + nk - 1 > n) then
          k = k0
          do while (ia < nk)
            ib = min(nk - ia, n - k + 1)
            ben(ia + 1:ia + ib) = enk(k:k + ib - 1)
            bet(ia + 1:ia + ib) = etk(k:k + ib - 1)
            be1(ia + 1:ia + ib) = e1k(k:k + ib - 1)
            be2(ia + 1:ia + ib) = e2k(k:k + ib - 1)
            ia = ia + ib
            k = 1
          end do
        end if
        if (m == 1) then
          if (ia == 0) then
            call hex_solve_batch(hp, nk, enk(k0:k0 + nk - 1), etk(k0:k0 + nk - 1), &
                                 statev(il1 + h:il1 + h + nk - 1), &
                                 statev(il2 + h:il2 + h + nk - 1), statev(ic + h:ic + h + nk - 1), &
                                 statev(is + h:is + h + nk - 1), statev(it + h:it + h + nk - 1), &
                                 l1n(h:h + nk - 1), l2n(h:h + nk - 1), bc, bsn, tn(h:h + nk - 1), &
                                 breg, bs1, bs2, bv, bds1, bds2, bdv, ok, open1=.true., &
                                 e1=e1k(k0:k0 + nk - 1), e2=e2k(k0:k0 + nk - 1))
          else
            call hex_solve_batch(hp, nk, ben, bet, statev(il1 + h:il1 + h + nk - 1), &
                                 statev(il2 + h:il2 + h + nk - 1), statev(ic + h:ic + h + nk - 1), &
                                 statev(is + h:is + h + nk - 1), statev(it + h:it + h + nk - 1), &
                                 l1n(h:h + nk - 1), l2n(h:h + nk - 1), bc, bsn, tn(h:h + nk - 1), &
                                 breg, bs1, bs2, bv, bds1, bds2, bdv, ok, open1=.true., &
                                 e1=be1(1:nk), e2=be2(1:nk))
          end if
          if (.not. ok) then
            do i = 1, nk
              if (breg(i) == -99) exit
            end do
            k = mod(h + i - 2, n) + 1
            status = HM_ERR_NO_CONVERGENCE
            info(1) = real(k, wp)
            info(2) = 180.0_wp*real(k - 1, wp)/real(n, wp)
            return
          end if
          ! d/d(en, et) = d/d(l1, l2) times (-l1, -l2)
          do i = 1, nk
            ml1(i) = -l1n(h + i - 1)
            ml2(i) = -l2n(h + i - 1)
          end do
        else
          ! sub-increments: the scalar path, sensitivities carried (hex_chain)
          do i = 1, nk
            hk = h + i - 1
            k = mod(hk - 1, n) + 1
            c = statev(ic + hk)
            s = statev(is + hk)
            t = statev(it + hk)
            l1 = statev(il1 + hk)
            l2 = statev(il2 + hk)
            call hex_chain(hp, m, rm, expm_small(-enk(k)*rm), expm_small(-etk(k)*rm), &
                           l1, l2, c, s, t, r, zin, ok)
            if (.not. ok) then
              status = HM_ERR_NO_CONVERGENCE
              info(1) = real(k, wp)
              info(2) = 180.0_wp*real(k - 1, wp)/real(n, wp)
              return
            end if
            do j = 1, 2
              bds1(j, i) = dot_product(r%ds1, zin(:, j))
              bds2(j, i) = dot_product(r%ds2, zin(:, j))
              bdv(j, i) = dot_product(r%dv, zin(:, j))
            end do
            bc(i) = r%c
            bsn(i) = r%s
            tn(hk) = r%t
            l1n(hk) = l1
            l2n(hk) = l2
            breg(i) = r%regime
            bs1(i) = r%s1
            bs2(i) = r%s2
            bv(i) = r%v
            ml1(i) = 1.0_wp
            ml2(i) = 1.0_wp
          end do
        end if
        ! the new state and the direction's Love terms, all hexagons of the batch alike (no
        ! running sum: it vectorises), one cohort's part of the batch at a time (consecutive
        ! directions k = hk - ho); d(W' v s)/d en = W' (d(v s)/d en + g v s): the weight's
        ! sensitivity
        ia = 1
        do while (ia <= nk)
          ho = ((h + ia - 2)/n)*n
          ib = min(nk, ho + n - h + 1)
          hf = merge(ho, 0, lossopen)
          do i = ia, ib
            hk = h + i - 1
            k = hk - ho
            fix = 1.5_wp - 0.5_wp*(bc(i)*bc(i) + bsn(i)*bsn(i))
            cn(hk) = bc(i)*fix
            sn(hk) = bsn(i)*fix
            x = statev(iw + hk)*fh(k + hf)
            wn(hk) = x
            g = gh(k + hf)
            q1(k) = q1(k) + x*bs1(i)
            q2(k) = q2(k) + x*bs2(i)
            qv(k) = qv(k) + x*bv(i)
            q1e(k) = q1e(k) + x*(bds1(1, i)*ml1(i) + g*bs1(i))
            q1t(k) = q1t(k) + x*(bds1(2, i)*ml2(i))
            q2e(k) = q2e(k) + x*(bds2(1, i)*ml1(i) + g*bs2(i))
            q2t(k) = q2t(k) + x*(bds2(2, i)*ml2(i))
            qve(k) = qve(k) + x*(bdv(1, i)*ml1(i) + g*bv(i))
            qvt(k) = qvt(k) + x*(bdv(2, i)*ml2(i))
            opn(hk) = merge(1.0_wp, 0.0_wp, breg(i) == REGIME_OPEN)
            bw(i) = w(k)*x
          end do
          ia = ib + 1
        end do
        ! the weight sums, in hexagon order
        do i = 1, nk
          wsum = wsum + bw(i)
          if (breg(i) == REGIME_OPEN) then
            fo = fo + bw(i)
          else if (breg(i) /= REGIME_STICK) then
            fs = fs + bw(i)
          end if
        end do
      end do
      kg = kb + 1
    end do

    ! the new hexagons of the contractive directions: weight wb = Omega (exp(lambda en) - 1),
    ! volume vb, no force; d(wb vb)/d en = Omega lambda exp(lambda en) vb
    call birth_hexagon(par, cb, sb, l1b, l2b)
    vb = 0.5_wp*hp%h*l2b*(l1b + par%d0)
    tb = 0.0_wp
    if (loaded) then
      tb = tbl
      l1b = l1bl
      l2b = l2bl
      vb = vbl
    end if
    wbsum = 0.0_wp
    ! (Omega cohort by cohort, so that the loops vectorise; bw holds it)
    do k = 1, n
      bw(k) = statev(iw + k)
    end do
    do coh = 2, nc
      do k = 1, n
        bw(k) = bw(k) + statev(iw + (coh - 1)*n + k)
      end do
    end do
    ! (the contractive directions selected by a factor 1 or 0, in wb first, not by merge: with
    ! the terms in a merge, or the factor in the same loop, the compiler keeps a branch, since
    ! the products might trap, and the loop does not vectorise; the terms are finite, so the
    ! factor 0 gives a zero as merge did, and the factor 1 comes first, so that the products
    ! and their rounding are those of the merge form)
    do k = 1, n
      wb(k) = merge(1.0_wp, 0.0_wp, enk(k) > 0.0_wp)
    end do
    if (.not. loaded) then
      do k = 1, n
        om = bw(k)
        x = wb(k)
        wb(k) = x*(om*(ek(k) - 1.0_wp))
        qv(k) = qv(k) + wb(k)*vb
        qve(k) = qve(k) + x*om*par%lambda_h*ek(k)*vb
      end do
    else
      ! loaded births: their Love terms v s1 = v s2 = v p and v, with the weight; their state
      ! is a function of the start of the increment (p, e), so only the weight depends on
      ! deps: d(wb v p)/d en = Omega lambda exp(lambda en) v p
      vpb = vb*pb
      do k = 1, n
        om = bw(k)
        x = wb(k)
        wb(k) = x*(om*(ek(k) - 1.0_wp))
        g = x*om*par%lambda_h*ek(k)
        q1(k) = q1(k) + wb(k)*vpb
        q2(k) = q2(k) + wb(k)*vpb
        qv(k) = qv(k) + wb(k)*vb
        q1e(k) = q1e(k) + g*vpb
        q2e(k) = q2e(k) + g*vpb
        qve(k) = qve(k) + g*vb
      end do
    end if
    do k = 1, n
      wbsum = wbsum + w(k)*wb(k)
    end do
    wsum = wsum + wbsum
    do k0 = 1, n, CHUNK
      nk = min(CHUNK, n - k0 + 1)
      call love_chunk(zs, zt, nk, w(k0:k0 + nk - 1), pn(k0:k0 + nk - 1, 1), &
                      pn(k0:k0 + nk - 1, 2), pn(k0:k0 + nk - 1, 3), q1(k0:k0 + nk - 1), &
                      q2(k0:k0 + nk - 1), qv(k0:k0 + nk - 1), q1e(k0:k0 + nk - 1), &
                      q1t(k0:k0 + nk - 1), q2e(k0:k0 + nk - 1), q2t(k0:k0 + nk - 1), &
                      qve(k0:k0 + nk - 1), qvt(k0:k0 + nk - 1))
    end do
    acc%sdev = zs(1:3)
    acc%s2sum = zs(4)
    acc%vsum = zs(5)
    acc%vvec = zs(6:8)
    acc%vt = zs(9)
    acc%bmat(1, 1) = zt(1)
    acc%bmat(2, 1) = zt(2)
    acc%bmat(3, 1) = zt(3)
    acc%bmat(2, 2) = zt(4)
    acc%bmat(3, 2) = zt(5)
    acc%bmat(3, 3) = zt(6)
    acc%cvec = zt(7:9)
    acc%evec = zt(10:12)
    acc%a22 = zt(13)
    acc%bmat(1, 2) = acc%bmat(2, 1)
    acc%bmat(1, 3) = acc%bmat(3, 1)
    acc%bmat(2, 3) = acc%bmat(3, 2)
    if (.not. (acc%vsum > 0.0_wp .and. wsum > 0.0_wp)) then
      status = HM_ERR_NO_CONVERGENCE
      return
    end if
    rv = 1.0_wp/acc%vsum
    sig = (acc%sdev + [acc%s2sum, acc%s2sum, 0.0_wp])*rv
    asum = acc%vsum/hp%h
    do i = 1, 3
      ddsdde(:, i) = acc%bmat(:, i) + acc%evec(i)*[1.0_wp, 1.0_wp, 0.0_wp] - sig*acc%vvec(i)
    end do
    do i = 1, 2
      ddsdde(:, i) = ddsdde(:, i) + acc%cvec + acc%a22*[1.0_wp, 1.0_wp, 0.0_wp] - sig*acc%vt
    end do
    ddsdde = ddsdde*rv

    ! the births enter the stored state: the merge rule (merge_listed), in two stages over the
    ! directions (each direction's merges in the rule's order), the full merges of each stage
    ! packed and done by merge_hex_batch [choice: vectorised, the divisions of about 40 merges a
    ! call at 10 % axial strain no longer one by one; the same operations per merge, so the
    ! results do not change]. fl, no longer needed, lists the directions of the full merges.
    ! One pass over the directions: 1. an open cohort 2 joins cohort 3 (copied into an empty
    ! one; a full merge listed in fl(1:nm)), or swaps with a closed one; 2. the births join
    ! cohort 2, or fill it when empty (a full merge listed in fl(n + 1:n + nb); where cohort 2
    ! waits for its full merge into cohort 3, the births fill it after that merge)
    nm = 0
    nb = 0
    do k = 1, n
      if (.not. wb(k) > 0.0_wp) cycle
      h = n + k
      if (wn(h) > 0.0_wp .and. opn(h) > 0.0_wp) then
        j = h + n
        if (wn(j) == 0.0_wp) then
          cn(j) = cn(h); sn(j) = sn(h); tn(j) = tn(h)
          l1n(j) = l1n(h); l2n(j) = l2n(h); wn(j) = wn(h)
          wn(h) = 0.0_wp
        else if (opn(j) > 0.0_wp) then
          nm = nm + 1
          fl(nm) = k
          cycle
        else
          c = cn(h); s = sn(h); t = tn(h); l1 = l1n(h); l2 = l2n(h); x = wn(h)
          cn(h) = cn(j); sn(h) = sn(j); tn(h) = tn(j)
          l1n(h) = l1n(j); l2n(h) = l2n(j); wn(h) = wn(j)
          cn(j) = c; sn(j) = s; tn(j) = t
          l1n(j) = l1; l2n(j) = l2; wn(j) = x
        end if
      end if
      if (wn(h) == 0.0_wp) then
        cn(h) = cb; sn(h) = sb; tn(h) = tb
        l1n(h) = l1b; l2n(h) = l2b; wn(h) = wb(k)
      else
        nb = nb + 1
        fl(n + nb) = k
      end if
    end do
    call merge_listed(nm, fl(1:nm), n, 2*n, .false., wb, cb, sb, tb, l1b, l2b, cn, sn, tn, &
                      l1n, l2n, wn)
    do i = 1, nm
      h = n + fl(i)
      cn(h) = cb; sn(h) = sb; tn(h) = tb
      l1n(h) = l1b; l2n(h) = l2b; wn(h) = wb(fl(i))
    end do
    call merge_listed(nb, fl(n + 1:n + nb), 0, n, .true., wb, cb, sb, tb, l1b, l2b, cn, sn, &
                      tn, l1n, l2n, wn)

    ! (the six blocks summed hexagon by hexagon first, into fh, no longer needed; then four
    ! independent partial sums: both loops vectorise)
    do h = 1, nh
      fh(h) = ((cn(h) + sn(h)) + (tn(h) + l1n(h))) + (l2n(h) + wn(h))
    end do
    chk4 = 0.0_wp
    do h = 1, nh - 3, 4
      chk4 = chk4 + fh(h:h + 3)
    end do
    do h = 4*(nh/4) + 1, nh
      chk4(1) = chk4(1) + fh(h)
    end do
    chk = asum + wsum + sum(sig) + sum(ddsdde) + ((chk4(1) + chk4(2)) + (chk4(3) + chk4(4)))
    if (.not. finite(chk)) then
      status = HM_ERR_NO_CONVERGENCE
      info = 0.0_wp
      sig = 0.0_wp
      ddsdde = 0.0_wp
      return
    end if

    statev(ic + 1:ic + nh) = cn
    statev(is + 1:is + nh) = sn
    statev(it + 1:it + nh) = tn
    statev(il1 + 1:il1 + nh) = l1n
    statev(il2 + 1:il2 + nh) = l2n
    statev(iw + 1:iw + nh) = wn
    if (iand(par%renew_rule, RENEW_PACKING) /= 0) then
      ! void ratio of the packing: the grains are conserved, the area follows the strain
      ! (exactly, as l1 l2 of every hexagon does)
      statev(HS_VOID) = (1.0_wp + statev(HS_VOID))*expm_small(-tr) - 1.0_wp
    else
      ! void ratio: the number-weighted mean hexagon area (Eq. 24 generalised)
      statev(HS_VOID) = asum/(wsum*2.0_wp*pi*par%rg**2) - 1.0_wp
    end if
    statev(HS_FRAC_SLIDE) = min(1.0_wp, fs/wsum)
    statev(HS_FRAC_OPEN) = min(1.0_wp, fo/wsum)
    statev(HS_NSUB) = real(m, wp)
    status = HM_OK
  end subroutine renew_core

  !> The first position at or after p whose bit in bits (bit i - 1 of word j: position
  !> 64 (j - 1) + i) is one (one) or zero (not one); past the last word: 64 size(bits) + 1.
  pure integer function next_bit(bits, p, one) result(q)
    integer(int64), intent(in) :: bits(:)  !! the bits, 64 to a word
    integer, intent(in) :: p               !! first position looked at (>= 1)
    logical, intent(in) :: one             !! look for a one, else for a zero
    integer(int64) :: x
    integer :: j
    j = (p - 1)/64 + 1
    if (j > size(bits)) then
      q = p
      return
    end if
    x = bits(j)
    if (.not. one) x = not(x)
    x = iand(x, shiftl(-1_int64, mod(p - 1, 64)))
    do while (x == 0_int64)
      j = j + 1
      if (j > size(bits)) then
        q = 64*size(bits) + 1
        return
      end if
      x = bits(j)
      if (.not. one) x = not(x)
    end do
    q = 64*(j - 1) + trailz(x) + 1
  end function next_bit

  !> Survival factor fh over the increment of every hexagon (direction k, cohort c: entry
  !> (c - 1) NDIR + k) and gh = d log(fh)/d deps_nn, for the tangent; without RENEW_LOSS_OPEN
  !> those of direction k only, in entry k (every cohort has them). Contractive directions
  !> keep their hexagons (fh = 1, gh = 0). In a dilative direction the weight
  !> Omega (1 - exp(LAMBDA_H deps_nn)) is lost (Omega: the direction's total weight):
  !> - RENEW_RULE without RENEW_LOSS_OPEN: every cohort loses the same fraction
  !>   (fh = exp(LAMBDA_H deps_nn), gh = LAMBDA_H) [choice: the prototype's];
  !> - with RENEW_LOSS_OPEN: from the open cohorts first (contact 1 open at the start of the
  !>   increment, d1 >= 2 r_g: they carry no force), in proportion to their weights; the
  !>   closed cohorts lose only the rest, if the open weight does not suffice, in proportion
  !>   [choice, docs/critical_state.md#birth-rules-tried: a hexagon disappears when its
  !>   contacts are lost; a hexagon that carries force in a dilative direction must first be
  !>   stretched open. The state at the start of the increment decides (first order in the
  !>   increment, like the births)]. A direction whose cohorts are all open or all closed
  !>   loses in proportion.
  pure subroutine loss_fractions(par, statev, enk, ek, gk, fh, gh)
    type(hmod_params), intent(in) :: par  !! parameters
    real(wp), intent(in), contiguous :: statev(:)   !! state at the start of the increment
    real(wp), intent(in), contiguous :: enk(:)      !! n.deps.n per direction, compression > 0 (-)
    real(wp), intent(in), contiguous :: ek(:)       !! exp(LAMBDA_H n.deps.n) per direction (-)
    real(wp), intent(in), contiguous :: gk(:)       !! LAMBDA_H where dilative, else 0 (-)
    real(wp), intent(out), contiguous :: fh(:)      !! survival factor per hexagon (-)
    real(wp), intent(out), contiguous :: gh(:)      !! d log(fh)/d deps_nn per hexagon (-)
    real(wp) :: om, wo, wc, ls, x
    logical :: op(par%ncoh)
    integer :: n, nh, k, coh, h, is, il2, iw
    n = par%ndir
    nh = n*par%ncoh
    do k = 1, n
      fh(k) = merge(ek(k), 1.0_wp, enk(k) < 0.0_wp)
      gh(k) = gk(k)
    end do
    ! (without RENEW_LOSS_OPEN every cohort has its direction's: only fh(1:n), gh(1:n) set)
    if (iand(par%renew_rule, RENEW_LOSS_OPEN) == 0) return
    do coh = 2, par%ncoh
      fh((coh - 1)*n + 1:coh*n) = fh(1:n)
      gh((coh - 1)*n + 1:coh*n) = gh(1:n)
    end do
    is = hmod_block_start(HB_SINA, nh) - 1
    il2 = hmod_block_start(HB_L2, nh) - 1
    iw = hmod_block_start(HB_W, nh) - 1
    do k = 1, n
      if (.not. enk(k) < 0.0_wp) cycle
      om = 0.0_wp
      wo = 0.0_wp
      do coh = 1, par%ncoh
        h = (coh - 1)*n + k
        x = statev(iw + h)
        om = om + x
        ! contact 1 open: d1 = l2/(2 sin(alpha)) >= 2 r_g
        op(coh) = x > 0.0_wp .and. 0.5_wp*statev(il2 + h) >= par%d0*statev(is + h)
        if (op(coh)) wo = wo + x
      end do
      wc = om - wo
      if (.not. (wo > 0.0_wp .and. wc > 0.0_wp)) cycle
      ls = om*(1.0_wp - ek(k))
      do coh = 1, par%ncoh
        h = (coh - 1)*n + k
        if (wo > ls) then
          ! the open cohorts lose ls: W (1 - ls/wo); d/d en of ls is -Omega LAMBDA_H ek
          if (op(coh)) then
            fh(h) = (wo - ls)/wo
            gh(h) = om*par%lambda_h*ek(k)/(wo - ls)
          else
            fh(h) = 1.0_wp
            gh(h) = 0.0_wp
          end if
        else
          ! the open cohorts are lost; the closed ones keep Omega ek between them
          if (op(coh)) then
            fh(h) = 0.0_wp
            gh(h) = 0.0_wp
          else
            fh(h) = om*ek(k)/wc
            gh(h) = par%lambda_h
          end if
        end if
      end do
    end do
  end subroutine loss_fractions

  !> Void ratio of the hexagons that carry force (both contacts closed or contact 2 open with
  !> contact 1 closed: N1 > 0 or N2 > 0), weighted by w_k W_ck, in the state at the start of the
  !> increment (Eq. 24 generalised); the void ratio of all hexagons if none carries force.
  !> [choice: the open hexagons are a mechanism whose area follows the rule for open hexagons,
  !> not the packing; the load-bearing skeleton is the packing new contacts form in]
  pure real(wp) function closed_void_ratio(par, statev, w) result(e)
    type(hmod_params), intent(in) :: par  !! parameters
    real(wp), intent(in), contiguous :: statev(:)   !! state at the start of the increment
    real(wp), intent(in), contiguous :: w(:)        !! direction weights (-)
    real(wp) :: c, s, l1, l2, d1, d2, x, asum, wsum
    integer :: k, coh, h, nh
    nh = par%ndir*par%ncoh
    asum = 0.0_wp
    wsum = 0.0_wp
    do coh = 1, par%ncoh
      do k = 1, par%ndir
        h = (coh - 1)*par%ndir + k
        c = statev(hmod_block_start(HB_COSA, nh) + h - 1)
        s = statev(hmod_block_start(HB_SINA, nh) + h - 1)
        l1 = statev(hmod_block_start(HB_L1, nh) + h - 1)
        l2 = statev(hmod_block_start(HB_L2, nh) + h - 1)
        d1 = 0.5_wp*l2/s
        d2 = l1 - 2.0_wp*d1*c
        if (.not. (d1 < par%d0 .or. d2 < par%d0)) cycle
        x = w(k)*statev(hmod_block_start(HB_W, nh) + h - 1)
        asum = asum + x*0.5_wp*l2*(l1 + d2)
        wsum = wsum + x
      end do
    end do
    if (wsum > 0.0_wp) then
      e = asum/(wsum*2.0_wp*pi*par%rg**2) - 1.0_wp
    else
      e = statev(HS_VOID)
    end if
  end function closed_void_ratio

  !> Opening angle of the hexagons born: ALPHA_BIRTH, or (ALPHA_BIRTH = 0) the angle at which
  !> a just-touching hexagon has the void ratio e: that of the hexagons that carry force
  !> (closed_void_ratio) [choice, docs/critical_state.md#birth-rules-tried: new contacts
  !> form in the packing as it is, so a new hexagon is as dense as the load-bearing skeleton],
  !> or with RENEW_PACKING the packing's, (1 + e0) exp(-eps_v) - 1 [choice: the same
  !> argument with the density of the whole packing, the only void ratio that is a property of
  !> the grains and the volume, not of the hexagon description; at the start it gives alpha_0,
  !> the angle the initial hexagons were built with]:
  !> area 2 d0^2 sin(a)(1 + cos(a)) = 2 pi rg^2 (1 + e), i.e. sin(a)(1 + cos(a)) = pi (1 + e)/4,
  !> solved on (0, 60] deg where the left side increases; a looser e than the just-touching
  !> hexagon at 60 deg allows (e > 0.654) gives 60 deg, a denser one than at 20 deg gives 20 deg.
  pure subroutine birth_angle(par, e, cb, sb)
    type(hmod_params), intent(in) :: par         !! parameters
    real(wp), intent(in) :: e                  !! void ratio at the start of the increment (-)
    real(wp), intent(out) :: cb, sb            !! cos, sin of the birth angle
    real(wp) :: lo, hi, a, y, ca, sa, g, an
    integer :: it
    logical :: newton
    if (par%alpha_birth > 0.0_wp) then
      cb = cos(par%alpha_birth)
      sb = sin(par%alpha_birth)
      return
    end if
    y = 0.25_wp*pi*(1.0_wp + e)
    lo = pi/9.0_wp
    hi = pi/3.0_wp
    if (sin(hi)*(1.0_wp + cos(hi)) <= y) then
      a = hi
    else if (sin(lo)*(1.0_wp + cos(lo)) >= y) then
      a = lo
    else
      ! safeguarded Newton on g(a) = sin(a)(1 + cos(a)) - y, g' = cos(a) + cos(2 a) > 0 inside:
      ! the bracket [lo, hi] kept, a Newton step where it stays inside, else bisection; done
      ! after a Newton step below 1e-12 rad (quadratic convergence: the next would be below
      ! the rounding) or when the bracket is a few ulp wide [choice: about 6 evaluations of
      ! sin and cos instead of the 60 of a bisection, which was 8 % of a call's instructions;
      ! the root moves by round-off]
      a = 0.5_wp*(lo + hi)
      do it = 1, 60
        ca = cos(a)
        sa = sin(a)
        g = sa*(1.0_wp + ca) - y
        if (g == 0.0_wp) exit
        if (g < 0.0_wp) then
          lo = a
        else
          hi = a
        end if
        an = a - g/(ca + ca*ca - sa*sa)
        if (an > lo .and. an < hi) then
          newton = abs(an - a) < 1.0e-12_wp
          a = an
          if (newton) exit
        else
          a = 0.5_wp*(lo + hi)
          if (hi - lo <= 4.0_wp*spacing(hi)) exit
        end if
      end do
    end if
    cb = cos(a)
    sb = sin(a)
  end subroutine birth_angle

  !> The birth of RENEW_LOADED (docs/critical_state.md#loaded-births) [choice: a new
  !> hexagon forms in equilibrium with the stress the packing carries, as hmodel_init builds
  !> the initial hexagons in equilibrium with the initial stress, instead of just touching
  !> with no force]: hex_init under the isotropic mean stress p of the start of the increment
  !> (s1 = s2 = p), at the angle at which this LOADED hexagon has the packing's void ratio e,
  !> 0.5 l2 (l1 + d2) = 2 pi rg^2 (1 + e) [choice: the packing rule's argument with the
  !> overlaps the packing has; at the start (isotropic p0, e = e0) the birth is the initial
  !> hexagon itself: alpha_0, its overlaps and T1]. Newton steps from the just-touching angle
  !> (cb, sb on entry, birth_angle) with the just-touching derivative 2 d0^2 (cos a + cos 2a)
  !> (the loaded area differs from it by O(p/kn)), kept in [20, 60] deg as birth_angle; done
  !> when a step is below 1e-12 rad. `ok` is false (and cb, sb are left as they came: the
  !> births just touch, as with RENEW_PACKING alone) if p <= 0, if hex_init finds the forces
  !> inadmissible (an angle below the isotropic range of hmod_model:admissible_alpha0_range)
  !> or the overlaps do not settle, or if 80 steps do not converge. The Newton steps and
  !> hex_init's fixed point are taken together, one step each (below).
  pure subroutine loaded_birth(par, hp, p, e, cb, sb, tb, l1b, l2b, vb, ok)
    type(hmod_params), intent(in) :: par   !! parameters
    type(hex_params), intent(in) :: hp     !! contact constants
    real(wp), intent(in) :: p              !! mean stress at the start of the increment, compr. > 0
    real(wp), intent(in) :: e              !! the packing's void ratio (-)
    real(wp), intent(inout) :: cb, sb      !! cos, sin of the birth angle (just touching in)
    real(wp), intent(out) :: tb            !! T1 of the birth (force)
    real(wp), intent(out) :: l1b, l2b      !! its length and width (length)
    real(wp), intent(out) :: vb            !! its volume v = h l2 (l1 + d2)/2 (length^3)
    logical, intent(out) :: ok             !! a loaded birth was found
    real(wp) :: a, an, c, s, d1, d2, ar, atar, ratio
    integer :: it
    tb = 0.0_wp
    l1b = 0.0_wp
    l2b = 0.0_wp
    vb = 0.0_wp
    ok = .false.
    if (.not. p > 0.0_wp) return
    atar = 2.0_wp*pi*par%rg**2*(1.0_wp + e)
    a = atan2(sb, cb)
    d1 = par%d0
    d2 = par%d0
    ! the angle and the overlaps together: one step of hex_init's fixed point from the last
    ! overlaps, then one Newton step in the angle, until hex_init has settled at an angle whose
    ! step is below 1e-12 rad (both converge linearly at a rate of order p/kn: about six steps,
    ! where a full hex_init at every Newton angle took four to five of five to six steps each;
    ! its serial divisions were most of the loaded births' time)
    do it = 1, 80
      c = cos(a)
      s = sin(a)
      call hex_init(hp, c, s, p, p, tb, l1b, l2b, ok, ratio, d1_start=d1, d2_start=d2, nit=1)
      ! (settled, but the forces are not admissible at this angle: the fallback)
      if (.not. ok .and. ratio >= 0.0_wp) return
      d1 = 0.5_wp*l2b/s
      d2 = l1b - 2.0_wp*d1*c
      ar = 0.5_wp*l2b*(l1b + d2)
      an = a + (atar - ar)/(2.0_wp*par%d0**2*(c + c*c - s*s))
      an = min(max(an, pi/9.0_wp), pi/3.0_wp)
      if (ok .and. abs(an - a) < 1.0e-12_wp) exit
      if (it == 80) then
        ok = .false.
        return
      end if
      a = an
    end do
    cb = c
    sb = s
    vb = 0.5_wp*hp%h*l2b*(l1b + d2)
  end subroutine loaded_birth

  !> The births enter the stored state (renew_core, in two stages). Three cohorts per
  !> direction [choice, docs/critical_state.md#cohorts]: 1 the initial population, 2 the renewed
  !> hexagons that carry force, 3 the renewed hexagons that have opened (carry nothing). The
  !> merge rule when full [choice: never average a closed hexagon with an open one, since the
  !> forces are not linear across opening (a mean of an overlap and a gap is a gap: the force
  !> of the closed one would be lost)]:
  !> - cohort 2 open after the increment: it joins cohort 3 (if cohort 3 is open or empty),
  !>   or the two swap (cohort 3 closed again);
  !> - the births join cohort 2 (or fill it, when empty).
  !> A merge (merge_hex): weights add; opening angle, branch lengths d1, d2 and T1 are the
  !> weight means [choice: N1, N2 are linear in d1, d2 while both are closed, so the merged normal
  !> forces are the weight means of the forces, and |T1| <= tan(phi_g) N1 holds for the mean
  !> when it holds for each]; then l1 = d2 + 2 d1 cos(alpha), l2 = 2 d1 sin(alpha) (Eqs 15-16).
  !>
  !> The full merges of one stage of renew_core (both weights positive), listed by direction
  !> ks(1:nm): hexagon a = ha + k into b = hb + k, or (birth) the births of weight wbk(k)
  !> (cos cb, sin sb, T1 tb: 0 unless loaded, lengths l1b, l2b) into b. Packed by CHUNK and
  !> done by merge_hex_batch; the few it cannot take (a large angle difference) by merge_hex.
  !> After a merge of a (not a birth) into b, a is empty.
  pure subroutine merge_listed(nm, ks, ha, hb, birth, wbk, cb, sb, tb, l1b, l2b, cn, sn, tn, &
                               l1n, l2n, wn)
    integer, intent(in) :: nm                !! merges
    integer, intent(in), contiguous :: ks(:)     !! their directions
    integer, intent(in) :: ha, hb            !! offsets of hexagons a and b (ha unused for births)
    logical, intent(in) :: birth             !! a is the birth of the direction
    real(wp), intent(in), contiguous :: wbk(:)   !! weight of the births per direction (-)
    real(wp), intent(in) :: cb, sb, l1b, l2b !! the birth hexagon: cos, sin, l1, l2
    real(wp), intent(in) :: tb               !! its T1 (force; 0: just touching)
    real(wp), intent(inout), contiguous :: cn(:), sn(:), tn(:), l1n(:), l2n(:), wn(:)  !! state
    real(wp) :: wa(CHUNK), ca(CHUNK), sa(CHUNK), ta(CHUNK), l1a(CHUNK), l2a(CHUNK)
    real(wp) :: wo(CHUNK), co(CHUNK), so(CHUNK), to(CHUNK), l1o(CHUNK), l2o(CHUNK)
    real(wp) :: bad(CHUNK)
    integer :: i0, np, i, k, b, nbad
    do i0 = 1, nm, CHUNK
      np = min(CHUNK, nm - i0 + 1)
      if (birth) then
        do i = 1, np
          wa(i) = wbk(ks(i0 + i - 1))
          ca(i) = cb
          sa(i) = sb
          ta(i) = tb
          l1a(i) = l1b
          l2a(i) = l2b
        end do
      else
        call gather_hex(np, ks(i0:i0 + np - 1), ha, cn, sn, tn, l1n, l2n, wn, ca, sa, ta, l1a, &
                        l2a, wa)
      end if
      call gather_hex(np, ks(i0:i0 + np - 1), hb, cn, sn, tn, l1n, l2n, wn, co, so, to, l1o, l2o, &
                      wo)
      call merge_hex_batch(np, wa, ca, sa, ta, l1a, l2a, wo, co, so, to, l1o, l2o, bad, nbad)
      do i = 1, np
        k = ks(i0 + i - 1)
        b = hb + k
        if (bad(i) > 0.0_wp) then
          call merge_hex(wa(i), ca(i), sa(i), ta(i), l1a(i), l2a(i), wn(b), cn(b), sn(b), &
                         tn(b), l1n(b), l2n(b))
        else
          wn(b) = wo(i)
          cn(b) = co(i)
          sn(b) = so(i)
          tn(b) = to(i)
          l1n(b) = l1o(i)
          l2n(b) = l2o(i)
        end if
        if (.not. birth) wn(ha + k) = 0.0_wp
      end do
    end do
  end subroutine merge_listed

  !> The hexagons h = off + ks(i) of the state, i = 1..np, packed (merge_listed).
  pure subroutine gather_hex(np, ks, off, cn, sn, tn, l1n, l2n, wn, c, s, t, l1, l2, w)
    integer, intent(in) :: np                  !! hexagons
    integer, intent(in) :: ks(np)              !! their directions
    integer, intent(in) :: off                 !! offset of their cohort in the state
    real(wp), intent(in), contiguous :: cn(:), sn(:), tn(:), l1n(:), l2n(:), wn(:)  !! state
    real(wp), intent(out) :: c(np), s(np), t(np), l1(np), l2(np), w(np)  !! packed copies
    integer :: i, h
    do i = 1, np
      h = off + ks(i)
      w(i) = wn(h)
      c(i) = cn(h)
      s(i) = sn(h)
      t(i) = tn(h)
      l1(i) = l1n(h)
      l2(i) = l2n(h)
    end do
  end subroutine gather_hex

  !> merge_hex on np packed pairs with both weights positive, branch-free (it vectorises): the
  !> same operations as merge_hex's series branches. On return bad = 1 where those do not apply
  !> (|sd| >= 0.1 cd or cd <= 0, or |f delta| >= 0.05: merge_hex must take the pair, the b
  !> arrays hold no result there), else -1; nbad counts them.
  pure subroutine merge_hex_batch(np, wa, ca, sa, ta, l1a, l2a, wb, cb, sb, tb, l1b, l2b, bad, &
                                  nbad)
    integer, intent(in) :: np                                    !! pairs
    real(wp), intent(in) :: wa(np), ca(np), sa(np), ta(np), l1a(np), l2a(np)  !! hexagons a
    real(wp), intent(inout) :: wb(np), cb(np), sb(np), tb(np), l1b(np), l2b(np)  !! b, the result
    real(wp), intent(out) :: bad(np)       !! > 0: not done here
    integer, intent(out) :: nbad           !! their number
    real(wp) :: wt, f, d1, d2, sd, cd, x, x2, dl, q, sr, c, s, ok
    integer :: i
    nbad = 0
    do i = 1, np
      wt = wa(i) + wb(i)
      f = wa(i)/wt
      d1 = (wa(i)*0.5_wp*l2a(i)/sa(i) + wb(i)*0.5_wp*l2b(i)/sb(i))/wt
      d2 = (wa(i)*(l1a(i) - l2a(i)*ca(i)/sa(i)) + wb(i)*(l1b(i) - l2b(i)*cb(i)/sb(i)))/wt
      tb(i) = (wa(i)*ta(i) + wb(i)*tb(i))/wt
      sd = sa(i)*cb(i) - ca(i)*sb(i)
      cd = ca(i)*cb(i) + sa(i)*sb(i)
      ok = merge(1.0_wp, 0.0_wp, cd > 0.0_wp)
      ok = merge(ok, 0.0_wp, abs(sd) < 0.1_wp*cd)
      x = sd/cd
      x2 = x*x
      dl = x*(1.0_wp - x2*(1.0_wp/3.0_wp - x2*(1.0_wp/5.0_wp - x2*(1.0_wp/7.0_wp &
           - x2*(1.0_wp/9.0_wp - x2*(1.0_wp/11.0_wp - x2*(1.0_wp/13.0_wp &
           - x2*(1.0_wp/15.0_wp - x2*(1.0_wp/17.0_wp)))))))))
      dl = f*dl
      ok = merge(ok, 0.0_wp, abs(dl) < 5.0e-2_wp)
      x2 = dl*dl
      q = 1.0_wp - x2*(0.5_wp - x2*(1.0_wp/24.0_wp - x2*(1.0_wp/720.0_wp - x2*(1.0_wp/40320.0_wp))))
      sr = dl*(1.0_wp - x2*(1.0_wp/6.0_wp - x2*(1.0_wp/120.0_wp - x2*(1.0_wp/5040.0_wp &
           - x2*(1.0_wp/362880.0_wp)))))
      c = cb(i)
      s = sb(i)*q + c*sr
      c = c*q - sb(i)*sr
      cb(i) = c
      sb(i) = s
      l2b(i) = 2.0_wp*d1*s
      l1b(i) = d2 + 2.0_wp*d1*c
      wb(i) = wt
      bad(i) = 1.0_wp - 2.0_wp*ok
      nbad = nbad + merge(0, 1, ok > 0.0_wp)
    end do
  end subroutine merge_hex_batch

  !> Merge hexagon a (weight wa) into hexagon b (weight wb): see merge_listed. An empty b
  !> (wb = 0) becomes a. The mean angle is alpha_b + f (alpha_a - alpha_b), f = wa/(wa + wb),
  !> with the difference from its sine and cosine and (cos, sin) of the mean by rotating b's:
  !> for the small differences and weight fractions of a birth (f of order LAMBDA_H deps_nn)
  !> by series, else by the intrinsics [choice: the births merge in every contractive
  !> direction at every increment; atan2 twice and sincos there cost more than the hexagon
  !> solves of the renewed cohorts]. Series: atan to t^17 for |t| < 0.1 (relative error
  !> below 1e-18), cos and sin as in hex_solve_batch for |delta| < 0.05 (error below 1e-20).
  pure subroutine merge_hex(wa, ca, sa, ta, l1a, l2a, wb, cb, sb, tb, l1b, l2b)
    real(wp), intent(in) :: wa, ca, sa, ta, l1a, l2a   !! hexagon a: weight, cos, sin, T1, l1, l2
    real(wp), intent(inout) :: wb, cb, sb, tb, l1b, l2b  !! hexagon b, the result
    real(wp) :: wt, f, d1, d2, sd, cd, x, x2, dl, q, sr, c
    if (.not. wa > 0.0_wp) return
    if (wb == 0.0_wp) then
      wb = wa; cb = ca; sb = sa; tb = ta; l1b = l1a; l2b = l2a
      return
    end if
    wt = wa + wb
    f = wa/wt
    d1 = (wa*0.5_wp*l2a/sa + wb*0.5_wp*l2b/sb)/wt
    d2 = (wa*(l1a - l2a*ca/sa) + wb*(l1b - l2b*cb/sb))/wt
    tb = (wa*ta + wb*tb)/wt
    ! alpha_a - alpha_b from its sine and cosine
    sd = sa*cb - ca*sb
    cd = ca*cb + sa*sb
    if (cd > 0.0_wp .and. abs(sd) < 0.1_wp*cd) then
      x = sd/cd
      x2 = x*x
      dl = x*(1.0_wp - x2*(1.0_wp/3.0_wp - x2*(1.0_wp/5.0_wp - x2*(1.0_wp/7.0_wp &
           - x2*(1.0_wp/9.0_wp - x2*(1.0_wp/11.0_wp - x2*(1.0_wp/13.0_wp &
           - x2*(1.0_wp/15.0_wp - x2*(1.0_wp/17.0_wp)))))))))
    else
      dl = atan2(sd, cd)
    end if
    dl = f*dl
    if (abs(dl) < 5.0e-2_wp) then
      x2 = dl*dl
      q = 1.0_wp - x2*(0.5_wp - x2*(1.0_wp/24.0_wp - x2*(1.0_wp/720.0_wp - x2*(1.0_wp/40320.0_wp))))
      sr = dl*(1.0_wp - x2*(1.0_wp/6.0_wp - x2*(1.0_wp/120.0_wp - x2*(1.0_wp/5040.0_wp &
           - x2*(1.0_wp/362880.0_wp)))))
    else
      q = cos(dl)
      sr = sin(dl)
    end if
    c = cb
    cb = c*q - sb*sr
    sb = sb*q + c*sr
    l2b = 2.0_wp*d1*sb
    l1b = d2 + 2.0_wp*d1*cb
    wb = wt
  end subroutine merge_hex

  !> One hexagon through m equal sub-increments (the scalar path of a sub-incremented call):
  !> lengths scaled by e1 = exp(-en/m), e2 = exp(-et/m) each time (Eqs 9-10), solved at the end
  !> of each (hex_solve), the angle renormalised between them, and the sensitivities carried:
  !> on return zin = d(l1, l2, alpha_old, T_old)/d(en, et) of the last solve, so that the
  !> derivative of any output q of r is dot_product(r%dq, zin(:, i)).
  pure subroutine hex_chain(hp, m, rm, e1, e2, l1, l2, c, s, t, r, zin, ok)
    type(hex_params), intent(in) :: hp     !! contact constants
    integer, intent(in) :: m               !! sub-increments
    real(wp), intent(in) :: rm             !! 1/m
    real(wp), intent(in) :: e1, e2         !! length factors of one sub-increment (-)
    real(wp), intent(inout) :: l1, l2      !! lengths: at the start, on return at the end
    real(wp), intent(inout) :: c, s, t     !! cos, sin of alpha and T1 at the start
    type(hex_result), intent(out) :: r     !! the last solve
    real(wp), intent(out) :: zin(4, 2)     !! sensitivities of the last solve's inputs
    logical, intent(out) :: ok             !! false if a solve failed
    real(wp) :: jac(4, 2), fix
    integer :: i, j
    ! jac: d(alpha, T1, l1, l2) / d(en, et) of the current sub-increment state
    jac = 0.0_wp
    zin = 0.0_wp
    do j = 1, m
      l1 = l1*e1
      l2 = l2*e2
      zin(1, :) = e1*jac(3, :)
      zin(1, 1) = zin(1, 1) - l1*rm
      zin(2, :) = e2*jac(4, :)
      zin(2, 2) = zin(2, 2) - l2*rm
      zin(3, :) = jac(1, :)
      zin(4, :) = jac(2, :)
      call hex_solve(hp, l1, l2, c, s, t, r, ok)
      if (.not. ok) return
      do i = 1, 2
        jac(1, i) = dot_product(r%da, zin(:, i))
        jac(2, i) = dot_product(r%dt, zin(:, i))
      end do
      jac(3, :) = zin(1, :)
      jac(4, :) = zin(2, :)
      if (j < m) then
        fix = 1.5_wp - 0.5_wp*(r%c*r%c + r%s*r%s)
        c = r%c*fix
        s = r%s*fix
        t = r%t
      end if
    end do
  end subroutine hex_chain

  !> Add a batch of nk hexagons to the running sums of the Love average and of its tangent
  !> (Eq. 21), in direction order, with t(x)t = I - n(x)n, I = (1, 1, 0):
  !> sum w [s1 nn + s2 tt] = sum w (s1 - s2) nn + sum w s2 I, and likewise for the tangent.
  !> zs: stress and volume sums, zt: tangent sums; (a1e, a1t), (a2e, a2t), (ave, avt) =
  !> d(v s1, v s2, v)/d(en, et) of each hexagon. Two loops, each with few enough running sums
  !> to stay in registers: the sums are local scalars inside the loops (the dummies zs, zt
  !> would be loaded and stored at every hexagon), each taking its terms in direction order.
  !> The volume sums take every hexagon; the stress and tangent sums (second loop) skip those
  !> that carry no force and whose Love moments do not change with the strain (the open ones:
  !> their terms are exact zeros).
  pure subroutine love_chunk(zs, zt, nk, w, p1, p2, p3, s1, s2, v, a1e, a1t, a2e, a2t, ave, avt)
    real(wp), intent(inout) :: zs(9), zt(13)        !! running sums
    integer, intent(in) :: nk                       !! hexagons in the batch
    real(wp), intent(in) :: w(nk)                   !! quadrature weights (-)
    real(wp), intent(in) :: p1(nk), p2(nk), p3(nk)  !! n(x)n in Voigt form (11, 22, 12) (-)
    real(wp), intent(in) :: s1(nk), s2(nk), v(nk)   !! Love moments v s1, v s2 and volumes
    real(wp), intent(in) :: a1e(nk), a1t(nk), a2e(nk), a2t(nk), ave(nk), avt(nk)  !! their d/d(en, et)
    real(wp) :: x, y, b, wk, q1, q2, q3
    real(wp) :: z1, z2, z3, z4, z5, z6, z7, z8, z9, z10, z11, z12, z13, u1, u2, u3, u4
    integer :: k, j, nl, idx(nk + 1), live(nk)
    ! the hexagons that carry force or whose Love moments change with the strain, in direction
    ! order (a sum of magnitudes is zero only if each is; NaN or Inf keeps the hexagon, so that
    ! the final check sees it): the others add exact zeros to every sum but those of the volume
    do k = 1, nk
      live(k) = merge(0, 1, ((abs(s1(k)) + abs(s2(k))) + (abs(a1e(k)) + abs(a1t(k)))) &
                      + (abs(a2e(k)) + abs(a2t(k))) == 0.0_wp)
    end do
    nl = 0
    do k = 1, nk
      idx(nl + 1) = k
      nl = nl + live(k)
    end do
    z5 = zs(5); z6 = zs(6); z7 = zs(7); z8 = zs(8); z9 = zs(9)
    ! (not vectorised: the compiler's in-order vector sums cost 4.5 % of a call more here)
!GCC$ novector
    do k = 1, nk
      wk = w(k)
      y = wk*(ave(k) - avt(k))
      z5 = z5 + wk*v(k)
      z6 = z6 + y*p1(k)
      z7 = z7 + y*p2(k)
      z8 = z8 + y*p3(k)
      z9 = z9 + wk*avt(k)
    end do
    zs(5:9) = [z5, z6, z7, z8, z9]
    u1 = zs(1); u2 = zs(2); u3 = zs(3); u4 = zs(4)
    z1 = zt(1); z2 = zt(2); z3 = zt(3); z4 = zt(4); z5 = zt(5); z6 = zt(6); z7 = zt(7)
    z8 = zt(8); z9 = zt(9); z10 = zt(10); z11 = zt(11); z12 = zt(12); z13 = zt(13)
    do j = 1, nl
      k = idx(j)
      wk = w(k)
      q1 = p1(k)
      q2 = p2(k)
      q3 = p3(k)
      x = wk*(s1(k) - s2(k))
      u1 = u1 + x*q1
      u2 = u2 + x*q2
      u3 = u3 + x*q3
      u4 = u4 + wk*s2(k)
      b = wk*(a1e(k) - a1t(k) - a2e(k) + a2t(k))
      x = wk*(a1t(k) - a2t(k))
      y = wk*(a2e(k) - a2t(k))
      z1 = z1 + b*q1*q1
      z2 = z2 + b*q2*q1
      z3 = z3 + b*q3*q1
      z4 = z4 + b*q2*q2
      z5 = z5 + b*q3*q2
      z6 = z6 + b*q3*q3
      z7 = z7 + x*q1
      z8 = z8 + x*q2
      z9 = z9 + x*q3
      z10 = z10 + y*q1
      z11 = z11 + y*q2
      z12 = z12 + y*q3
      z13 = z13 + wk*a2t(k)
    end do
    zs(1:4) = [u1, u2, u3, u4]
    zt = [z1, z2, z3, z4, z5, z6, z7, z8, z9, z10, z11, z12, z13]
  end subroutine love_chunk



  !> With renewal (NCOH > 1) the fabric reported is that of cohort 1 (the initial population).
  !> Per-direction fabric of a state: angle of n, opening angle, forces, branch lengths,
  !> contact regime and hexagon void ratio (Eq. 24 generalised to d1, d2 /= 2 rg).
  pure subroutine hmodel_fabric(par, statev, theta, alpha, n1, t1, n2, d1, d2, regime, e)
    type(hmod_params), intent(in) :: par    !! parameters
    real(wp), intent(in) :: statev(:)     !! state
    real(wp), intent(out) :: theta(:)     !! direction angle of n (rad)
    real(wp), intent(out) :: alpha(:)     !! opening angle (rad)
    real(wp), intent(out) :: n1(:), t1(:), n2(:)  !! contact forces (force)
    real(wp), intent(out) :: d1(:), d2(:) !! branch lengths (length)
    integer, intent(out) :: regime(:)     !! REGIME_* codes
    real(wp), intent(out) :: e(:)         !! hexagon void ratio (-)
    integer :: k, n
    real(wp) :: c, s, l1, l2, area
    n = par%ndir
    do k = 1, n
      theta(k) = pi*real(k - 1, wp)/real(n, wp)
      c = statev(hmod_block_start(HB_COSA, n*par%ncoh) + k - 1)
      s = statev(hmod_block_start(HB_SINA, n*par%ncoh) + k - 1)
      t1(k) = statev(hmod_block_start(HB_T1, n*par%ncoh) + k - 1)
      l1 = statev(hmod_block_start(HB_L1, n*par%ncoh) + k - 1)
      l2 = statev(hmod_block_start(HB_L2, n*par%ncoh) + k - 1)
      alpha(k) = atan2(s, c)
      d1(k) = 0.5_wp*l2/s
      d2(k) = l1 - 2.0_wp*d1(k)*c
      n1(k) = max(0.0_wp, par%kn*(par%d0 - d1(k)))
      n2(k) = max(0.0_wp, par%kn*(par%d0 - d2(k)))
      regime(k) = hex_regime(par%mu, c, s, n1(k), n2(k), t1(k))
      area = 0.5_wp*l2*(l1 + d2(k))
      e(k) = area/(2.0_wp*pi*par%rg**2) - 1.0_wp
    end do
  end subroutine hmodel_fabric

end module hmod_physics
