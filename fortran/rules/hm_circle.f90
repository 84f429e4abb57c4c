!> Direction sets: points and weights as data, no physics.
!>
!> Circle (2D model): theta_k = (k - 1) pi / ndir, k = 1..ndir, over [0, pi) (n and -n are the
!> same hexagon), equal weights 1/ndir. The trapezoidal rule on a periodic integrand is
!> spectrally accurate for smooth integrands. Each direction is returned as the Voigt vector
!> pn(k, :) = (n1^2, n2^2, n1 n2) of n (x) n (one column per component, so that loops over the
!> directions read contiguous memory), so that n.deps.n = pn . (deps11, deps22, gamma12) with
!> engineering shear; t (x) t = (1, 1, 0) - pn.
module hm_circle
  use hm_kinds, only: wp, pi
  implicit none
  private

  integer, parameter :: RESYNC = 128  !! exact cos/sin every RESYNC points (a multiple of 4)

  public :: circle_directions

contains

  !> Fill pn(k, :) = (cos^2 theta_k, sin^2 theta_k, cos theta_k sin theta_k) and w(k) = 1/ndir.
  pure subroutine circle_directions(ndir, pn, w)
    integer, intent(in) :: ndir            !! number of directions
    real(wp), intent(out) :: pn(ndir, 3)   !! Voigt vectors of n (x) n, by rows (-)
    real(wp), intent(out) :: w(ndir)       !! weights, summing to 1 (-)
    real(wp) :: step, c2(4), s2(4), cr, sr, c1, s1, tmp(4)
    integer :: k, j, k0

    ! cos, sin of 2 theta by rotation: four interleaved chains (k, k+1, k+2, k+3), each
    ! advanced by 8 pi/ndir, restarted from exact values every RESYNC points
    step = 2.0_wp*pi/real(ndir, wp)        ! increment of 2 theta
    c1 = cos(step)
    s1 = sin(step)
    cr = cos(4.0_wp*step)
    sr = sin(4.0_wp*step)
    do k0 = 1, ndir, RESYNC
      c2(1) = cos(step*real(k0 - 1, wp))
      s2(1) = sin(step*real(k0 - 1, wp))
      do j = 2, 4
        c2(j) = c2(j - 1)*c1 - s2(j - 1)*s1
        s2(j) = s2(j - 1)*c1 + c2(j - 1)*s1
      end do
      do k = k0, min(ndir, k0 + RESYNC - 1), 4
        do j = 1, min(4, ndir - k + 1)
          pn(k + j - 1, 1) = 0.5_wp*(1.0_wp + c2(j))
          pn(k + j - 1, 2) = 0.5_wp*(1.0_wp - c2(j))
          pn(k + j - 1, 3) = 0.5_wp*s2(j)
        end do
        tmp = c2*cr - s2*sr
        s2 = s2*cr + c2*sr
        c2 = tmp
      end do
    end do
    w = 1.0_wp/real(ndir, wp)
  end subroutine circle_directions

end module hm_circle
