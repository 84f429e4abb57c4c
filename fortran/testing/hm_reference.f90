!> Speed references for benchmarks/bench_kernel.py and benchmarks/bench_microdir.py: the
!> straightforward explicit update of the same directions, without a tangent, written the plain
!> scalar way (one direction after the other, the linearised equations solved as printed).
!> Built only with the meson option -Dtesting=true (module hmicro._testing); not part of the
!> kernel, the UMAT library or the Abaqus single file, and not a model: it is first-order
!> explicit (the kernel integrates every increment exactly) and does no validation.
!>
!> H-model (hmodel_reference), per hexagon:
!>   * direction theta_k = (k - 1) pi / NDIR by cos/sin, n.deps.n and t.deps.t;
!>   * dl1 = -l1 n.deps.n, dl2 = -l2 t.deps.t (Eqs 9-10, current lengths);
!>   * d1, d2, N1, N2 from the stored l1, l2, alpha (Eqs 15-18);
!>   * the 3 x 3 incremental system of Eq. 20 (unknowns dd1, dd2, dalpha), elastic first,
!>     solved by Gaussian elimination with partial pivoting; if the elastic trial of T1 exceeds
!>     the Coulomb limit tan(phi_g)(N1 - kn dd1), the sliding system with xi = sign(trial);
!>   * an open hexagon (N1 or N2 <= 0) keeps its angle and carries nothing;
!>   * new alpha by cos/sin of dalpha; Love moments (Eqs 22-23) summed over directions (Eq. 21).
!> Microdirectional model (microdir_reference), per direction of the same half-sphere rule:
!>   dv = deps.n (Eq. 4), gn += E_n dv_n, gt trial += E_t dv_t projected on the Coulomb circle
!>   (Eq. 5), omega *= exp(LAMBDA dv_n), sigma = sum w omega sym(g (x) n) (Eq. 2); no cone.
module hm_reference
  use hm_kinds, only: wp, pi, deg
  use hmod_state, only: hmod_block_start, HB_COSA, HB_SINA, HB_T1, HB_L1, HB_L2
  use mdir_state, only: mdir_block_start, MDB_GN, MDB_GT1, MDB_GT2, MDB_OMEGA
  use hm_sphere, only: sphere_rule
  implicit none
  private

  public :: hmodel_reference, microdir_reference

contains

  !> Solve a x = b (3 x 3) by Gaussian elimination with partial pivoting.
  pure subroutine solve3(a, b, x)
    real(wp), intent(in) :: a(3, 3)   !! matrix
    real(wp), intent(in) :: b(3)      !! right-hand side
    real(wp), intent(out) :: x(3)     !! solution
    real(wp) :: m(3, 4), row(4), f
    integer :: i, j, p
    m(:, 1:3) = a
    m(:, 4) = b
    do j = 1, 3
      p = j - 1 + maxloc(abs(m(j:3, j)), 1)
      if (p /= j) then
        row = m(j, :)
        m(j, :) = m(p, :)
        m(p, :) = row
      end if
      do i = j + 1, 3
        f = m(i, j)/m(j, j)
        m(i, j:4) = m(i, j:4) - f*m(j, j:4)
      end do
    end do
    do i = 3, 1, -1
      x(i) = (m(i, 4) - dot_product(m(i, i + 1:3), x(i + 1:3)))/m(i, i)
    end do
  end subroutine solve3

  !> One explicit update of an H-model state (MODEL = 1 PROPS, a state made by the kernel)
  !> for an in-plane strain increment, compression positive; no tangent, no checks.
  pure subroutine hmodel_reference(props, deps, statev, sig)
    real(wp), intent(in) :: props(:)        !! PROPS of the H-model
    real(wp), intent(in) :: deps(3)         !! strain increment (11, 22, gamma12), compression > 0
    real(wp), intent(inout) :: statev(:)    !! state, updated
    real(wp), intent(out) :: sig(3)         !! new stress (11, 22, 12), compression > 0
    real(wp) :: kn, kt, mu, d0, h, theta, cn, sn, en, et, c, s, t, l1, l2, dl1, dl2
    real(wp) :: d1, d2, n1, n2, a(3, 3), b(3), x(3), trial, lim, xi, ca, sa, c2, s2
    real(wp) :: vs1, vs2, v, w, ssum(3), vsum
    integer :: n, k, ic, is, it, i1, i2
    kn = props(2)
    kt = props(3)
    mu = tan(props(4)*deg)
    d0 = 2.0_wp*props(6)
    h = 2.0_wp*props(6)
    n = nint(props(7))
    ic = hmod_block_start(HB_COSA, n) - 1
    is = hmod_block_start(HB_SINA, n) - 1
    it = hmod_block_start(HB_T1, n) - 1
    i1 = hmod_block_start(HB_L1, n) - 1
    i2 = hmod_block_start(HB_L2, n) - 1
    w = 1.0_wp/real(n, wp)
    ssum = 0.0_wp
    vsum = 0.0_wp
    do k = 1, n
      theta = pi*real(k - 1, wp)/real(n, wp)
      cn = cos(theta)
      sn = sin(theta)
      en = cn*cn*deps(1) + sn*sn*deps(2) + cn*sn*deps(3)
      et = sn*sn*deps(1) + cn*cn*deps(2) - cn*sn*deps(3)
      c = statev(ic + k)
      s = statev(is + k)
      t = statev(it + k)
      l1 = statev(i1 + k)
      l2 = statev(i2 + k)
      dl1 = -l1*en
      dl2 = -l2*et
      d1 = 0.5_wp*l2/s
      d2 = l1 - 2.0_wp*d1*c
      n1 = kn*(d0 - d1)
      n2 = kn*(d0 - d2)
      if (n1 > 0.0_wp .and. n2 > 0.0_wp) then
        ! Eq. 20, elastic: A = 0, B = kt d1, C = 0
        a(1, :) = [2.0_wp*c, 1.0_wp, -2.0_wp*d1*s]
        a(2, :) = [2.0_wp*s, 0.0_wp, 2.0_wp*d1*c]
        a(3, :) = [c, -1.0_wp, ((n1 - kt*d1)*s - t*c)/kn]
        b = [dl1, dl2, 0.0_wp]
        call solve3(a, b, x)
        trial = t + kt*d1*x(3)
        lim = mu*(n1 - kn*x(1))
        if (abs(trial) > lim) then
          ! sliding: A = xi mu sin a, B = 0, C = sin a (xi mu N1 - T1)/kn
          xi = sign(1.0_wp, trial)
          a(3, :) = [c + xi*mu*s, -1.0_wp, (n1*s - t*c)/kn]
          b(3) = s*(xi*mu*n1 - t)/kn
          call solve3(a, b, x)
          t = xi*mu*(n1 - kn*x(1))
        else
          t = trial
        end if
        ca = cos(x(3))
        sa = sin(x(3))
        c2 = c*ca - s*sa
        s2 = s*ca + c*sa
        c = c2
        s = s2
        d1 = d1 + x(1)
        d2 = d2 + x(2)
        n1 = kn*(d0 - d1)
        n2 = kn*(d0 - d2)
      else
        t = 0.0_wp
        n1 = 0.0_wp
        n2 = 0.0_wp
      end if
      l1 = l1 + dl1
      l2 = l2 + dl2
      d1 = 0.5_wp*l2/s
      d2 = l1 - 2.0_wp*d1*c
      ! Love moments (Eqs 22-23) in the frame (n, t) and the hexagon volume
      vs1 = 4.0_wp*n1*d1*c*c + 4.0_wp*t*d1*c*s + 2.0_wp*n2*d2
      vs2 = 4.0_wp*n1*d1*s*s - 4.0_wp*t*d1*c*s
      v = h*2.0_wp*d1*s*(d2 + d1*c)
      ssum(1) = ssum(1) + w*(vs1*cn*cn + vs2*sn*sn)
      ssum(2) = ssum(2) + w*(vs1*sn*sn + vs2*cn*cn)
      ssum(3) = ssum(3) + w*(vs1 - vs2)*cn*sn
      vsum = vsum + w*v
      statev(ic + k) = c
      statev(is + k) = s
      statev(it + k) = t
      statev(i1 + k) = l1
      statev(i2 + k) = l2
    end do
    sig = ssum/vsum
  end subroutine hmodel_reference

  !> One explicit update of a microdirectional state (MODEL = 2 PROPS) for a strain increment,
  !> compression positive, engineering shear; no cone, no tangent, no checks.
  pure subroutine microdir_reference(props, deps, statev, sig)
    real(wp), intent(in) :: props(:)        !! PROPS of the microdirectional model
    real(wp), intent(in) :: deps(6)         !! strain increment, compression > 0
    real(wp), intent(inout) :: statev(:)    !! state, updated
    real(wp), intent(out) :: sig(6)         !! new stress, compression > 0 (tensor shear)
    real(wp) :: e(3, 3), nv(3), t1v(3), t2v(3), dvec(3), gn, gt(2), tn, lim, om, g(3), gv(3)
    real(wp) :: en, et, mu, lambda
    real(wp), allocatable :: n(:, :), t1(:, :), t2(:, :), w(:)
    integer :: nd, k, ign, it1, it2, iom
    en = props(2)*props(6)
    et = props(3)*props(6)
    mu = tan(props(4)*deg)
    lambda = props(7)
    nd = nint(props(8))
    allocate (n(3, nd), t1(3, nd), t2(3, nd), w(nd))
    call sphere_rule(nd, n, t1, t2, w)
    e = reshape([deps(1), 0.5_wp*deps(4), 0.5_wp*deps(5), 0.5_wp*deps(4), deps(2), &
                 0.5_wp*deps(6), 0.5_wp*deps(5), 0.5_wp*deps(6), deps(3)], [3, 3])
    ign = mdir_block_start(MDB_GN, nd) - 1
    it1 = mdir_block_start(MDB_GT1, nd) - 1
    it2 = mdir_block_start(MDB_GT2, nd) - 1
    iom = mdir_block_start(MDB_OMEGA, nd) - 1
    sig = 0.0_wp
    do k = 1, nd
      nv = n(:, k)
      t1v = t1(:, k)
      t2v = t2(:, k)
      dvec = matmul(e, nv)                       ! Eq. 4: deps . n
      gn = statev(ign + k) + en*dot_product(nv, dvec)
      gt = [statev(it1 + k), statev(it2 + k)] + et*[dot_product(t1v, dvec), dot_product(t2v, dvec)]
      if (gn > 0.0_wp) then
        tn = sqrt(gt(1)**2 + gt(2)**2)
        lim = mu*gn
        if (tn > lim) gt = gt*(lim/tn)
      else
        gt = 0.0_wp
      end if
      om = statev(iom + k)*exp(lambda*dot_product(nv, dvec))
      g = max(gn, 0.0_wp)*nv + gt(1)*t1v + gt(2)*t2v
      gv = (w(k)*om)*g
      sig(1) = sig(1) + gv(1)*nv(1)
      sig(2) = sig(2) + gv(2)*nv(2)
      sig(3) = sig(3) + gv(3)*nv(3)
      sig(4) = sig(4) + 0.5_wp*(gv(1)*nv(2) + gv(2)*nv(1))
      sig(5) = sig(5) + 0.5_wp*(gv(1)*nv(3) + gv(3)*nv(1))
      sig(6) = sig(6) + 0.5_wp*(gv(2)*nv(3) + gv(3)*nv(2))
      statev(ign + k) = gn
      statev(it1 + k) = gt(1)
      statev(it2 + k) = gt(2)
      statev(iom + k) = om
    end do
  end subroutine microdir_reference

end module hm_reference
