!> Tensor maths shared by the models, in the kernel's Voigt convention (11, 22, 33, 12, 13, 23;
!> engineering shear strains): the symmetric eigenproblem, principal magnitudes of strain
!> increments (the sub-stepping rule of hm_substep), and the Voigt rows of a direction.
module hm_tensor
  use hm_kinds, only: wp
  implicit none
  private

  public :: sym_eigen, strain_tensor, strain_emax, strain_emax_2d, voigt_rows

contains

  !> Eigenvalues (descending) and eigenvectors (columns) of a symmetric 3x3 matrix, by cyclic
  !> Jacobi rotations (converges to round-off in a few sweeps).
  pure subroutine sym_eigen(a, lam, v)
    real(wp), intent(in) :: a(3, 3)      !! symmetric matrix
    real(wp), intent(out) :: lam(3)      !! eigenvalues, largest first
    real(wp), intent(out) :: v(3, 3)     !! eigenvectors (columns)
    real(wp) :: b(3, 3), off, th, t, c, s, tau, app, aqq, apq, tmp(3)
    integer :: sweep, p, q, r, i, j
    b = a
    v = 0.0_wp
    do i = 1, 3
      v(i, i) = 1.0_wp
    end do
    do sweep = 1, 50
      off = b(1, 2)**2 + b(1, 3)**2 + b(2, 3)**2
      if (off <= (epsilon(1.0_wp)*1.0e-3_wp)**2*(b(1, 1)**2 + b(2, 2)**2 + b(3, 3)**2) &
          .or. off == 0.0_wp) exit
      do p = 1, 2
        do q = p + 1, 3
          apq = b(p, q)
          if (apq == 0.0_wp) cycle
          app = b(p, p)
          aqq = b(q, q)
          th = (aqq - app)/(2.0_wp*apq)
          t = sign(1.0_wp, th)/(abs(th) + sqrt(th*th + 1.0_wp))
          c = 1.0_wp/sqrt(t*t + 1.0_wp)
          s = t*c
          tau = s/(1.0_wp + c)
          b(p, p) = app - t*apq
          b(q, q) = aqq + t*apq
          b(p, q) = 0.0_wp
          b(q, p) = 0.0_wp
          r = 6 - p - q
          tmp(1) = b(r, p)
          tmp(2) = b(r, q)
          b(r, p) = tmp(1) - s*(tmp(2) + tau*tmp(1))
          b(r, q) = tmp(2) + s*(tmp(1) - tau*tmp(2))
          b(p, r) = b(r, p)
          b(q, r) = b(r, q)
          do j = 1, 3
            tmp(1) = v(j, p)
            tmp(2) = v(j, q)
            v(j, p) = tmp(1) - s*(tmp(2) + tau*tmp(1))
            v(j, q) = tmp(2) + s*(tmp(1) - tau*tmp(2))
          end do
        end do
      end do
    end do
    lam = [b(1, 1), b(2, 2), b(3, 3)]
    ! sort descending
    do i = 1, 2
      j = i - 1 + maxloc(lam(i:3), 1)
      if (j /= i) then
        t = lam(i); lam(i) = lam(j); lam(j) = t
        tmp = v(:, i); v(:, i) = v(:, j); v(:, j) = tmp
      end if
    end do
  end subroutine sym_eigen

  !> Symmetric tensor of a Voigt strain (engineering shear halved).
  pure function strain_tensor(e) result(a)
    real(wp), intent(in) :: e(6)   !! Voigt strain (11, 22, 33, 12, 13, 23), engineering shear
    real(wp) :: a(3, 3)
    a(1, 1) = e(1); a(2, 2) = e(2); a(3, 3) = e(3)
    a(1, 2) = 0.5_wp*e(4); a(2, 1) = a(1, 2)
    a(1, 3) = 0.5_wp*e(5); a(3, 1) = a(1, 3)
    a(2, 3) = 0.5_wp*e(6); a(3, 2) = a(2, 3)
  end function strain_tensor

  !> Largest principal magnitude of a Voigt strain increment (rotation invariant).
  pure real(wp) function strain_emax(e)
    real(wp), intent(in) :: e(6)   !! Voigt strain, engineering shear
    real(wp) :: lam(3), v(3, 3)
    call sym_eigen(strain_tensor(e), lam, v)
    strain_emax = max(abs(lam(1)), abs(lam(3)))
  end function strain_emax

  !> Voigt rows of one direction: pn = n (x) n, pt_a = sym(t_a (x) n), so that
  !> (n.deps.n, t_a.deps.n) = (pn, pt_a) . deps with engineering shear, and the stress of a
  !> force g = gn n + gt1 t1 + gt2 t2 is sym(g (x) n) = gn pn + gt1 pt1 + gt2 pt2 (tensor shear).
  pure subroutine voigt_rows(n, t1, t2, q)
    real(wp), intent(in) :: n(3), t1(3), t2(3)  !! direction and tangent basis
    real(wp), intent(out) :: q(6, 3)            !! columns pn, pt1, pt2
    ! element by element (array constructors here cost a temporary per call)
    q(1, 1) = n(1)*n(1)
    q(2, 1) = n(2)*n(2)
    q(3, 1) = n(3)*n(3)
    q(4, 1) = n(1)*n(2)
    q(5, 1) = n(1)*n(3)
    q(6, 1) = n(2)*n(3)
    q(1, 2) = t1(1)*n(1)
    q(2, 2) = t1(2)*n(2)
    q(3, 2) = t1(3)*n(3)
    q(4, 2) = 0.5_wp*(t1(1)*n(2) + t1(2)*n(1))
    q(5, 2) = 0.5_wp*(t1(1)*n(3) + t1(3)*n(1))
    q(6, 2) = 0.5_wp*(t1(2)*n(3) + t1(3)*n(2))
    q(1, 3) = t2(1)*n(1)
    q(2, 3) = t2(2)*n(2)
    q(3, 3) = t2(3)*n(3)
    q(4, 3) = 0.5_wp*(t2(1)*n(2) + t2(2)*n(1))
    q(5, 3) = 0.5_wp*(t2(1)*n(3) + t2(3)*n(1))
    q(6, 3) = 0.5_wp*(t2(2)*n(3) + t2(3)*n(2))
  end subroutine voigt_rows

  !> Largest principal magnitude of an in-plane strain increment (11, 22, gamma12).
  pure real(wp) function strain_emax_2d(deps)
    real(wp), intent(in) :: deps(3)  !! strain increment (11, 22, gamma12) (-)
    strain_emax_2d = abs(0.5_wp*(deps(1) + deps(2))) + sqrt((0.5_wp*(deps(1) - deps(2)))**2 &
                     + (0.5_wp*deps(3))**2)
  end function strain_emax_2d

end module hm_tensor
