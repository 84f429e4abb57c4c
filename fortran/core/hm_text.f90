!> Numbers in messages: written without fixed widths, so that no value (NaN, Inf, 1e300, a
!> denormal) ever prints as Fortran's overflow asterisks. Used by every model's messages.
module hm_text
  use hm_kinds, only: wp
  implicit none
  private

  public :: num

contains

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

end module hm_text
