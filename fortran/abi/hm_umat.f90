!> The UMAT translation layer: NTENS/NDI/NSHR and sign conventions, status to PNEWDT.
!> No physics here. Steps of every call:
!>   1. check the stress layout (NTENS = 4: the first four Voigt components, plane strain or
!>      axisymmetric; NTENS = 6: 3D; the 2D model then requires zero out-of-plane strain);
!>   2. convert: FE convention (tension positive) -> model convention (compression positive),
!>      by a change of sign of stress and strain; Voigt order 11, 22, 33, 12, 13, 23 and
!>      engineering shear are kept. DDSDDE = d(-sig)/d(-eps) needs no sign change;
!>   3. call the material update (hm_material);
!>   4. convert back and pack STRESS, DDSDDE;
!>   5. (in umat) turn a failure into a PNEWDT cutback request or a fatal message.
module hm_umat
  use hm_kinds, only: wp
  use hm_status, only: HM_OK, HM_ERR_NTENS, HM_ERR_INCREMENT_TOO_LARGE, HM_ERR_NONFINITE_STRAIN, &
                       hm_status_recoverable
  use hm_material, only: material_update, material_update_batch, material_message, HM_MSG_LEN
  use, intrinsic :: iso_fortran_env, only: error_unit
  implicit none
  private

  real(wp), parameter, public :: PNEWDT_FATAL = 1.0e-6_wp  !! cutback asked for on fatal errors

  public :: umat_core, umat_core_batch, umat_report, umat_refused_tangent

contains

  !> Steps 1-4 of the UMAT with a status instead of PNEWDT (shared by umat, the C entry and
  !> the Python wrapper). On failure STRESS and STATEV are unchanged and DDSDDE is the
  !> identity (it is never used: the host abandons the increment).
  pure subroutine umat_core(stress, statev, ddsdde, dstran, props, ndi, nshr, nsub, status, info, &
                            stress_start)
    real(wp), intent(inout) :: stress(:)       !! STRESS(NTENS), tension positive
    real(wp), intent(inout) :: statev(:)       !! STATEV(NSTATV)
    real(wp), intent(out) :: ddsdde(:, :)      !! DDSDDE(NTENS, NTENS)
    real(wp), intent(in) :: dstran(:)          !! DSTRAN(NTENS), engineering shear
    real(wp), intent(in) :: props(:)           !! PROPS(NPROPS)
    integer, intent(in) :: ndi, nshr           !! direct and shear components
    integer, intent(out) :: nsub               !! sub-increments used
    integer, intent(out) :: status             !! HM_OK or an HM_ERR_* code
    real(wp), intent(out) :: info(4)           !! details for the message
    real(wp), intent(out), optional :: stress_start(:)  !! STRESS at the start of the increment
                                               !! (the initial state on the first call)
    real(wp) :: sig(6), deps(6), dd(6, 6), sig0(6)
    integer :: ntens

    ntens = size(stress)
    info = 0.0_wp
    nsub = 0
    ! 1. layout: both accepted layouts are the first NTENS components of the 3D Voigt vector
    if (.not. ((ntens == 4 .and. ndi == 3 .and. nshr == 1) .or. &
               (ntens == 6 .and. ndi == 3 .and. nshr == 3)) .or. &
        size(dstran) /= ntens .or. size(ddsdde, 1) /= ntens .or. size(ddsdde, 2) /= ntens) then
      status = HM_ERR_NTENS
      info(1:3) = [real(ntens, wp), real(ndi, wp), real(nshr, wp)]
      call identity(ddsdde)
      return
    end if
    ! 2. tension positive -> compression positive
    sig(1:ntens) = -stress
    sig(ntens + 1:6) = 0.0_wp
    deps(1:ntens) = -dstran
    deps(ntens + 1:6) = 0.0_wp
    ! 3. material
    call material_update(props, statev, sig, deps, dd, nsub, status, info, sig0)
    if (status /= HM_OK) then
      call identity(ddsdde)
      return
    end if
    if (present(stress_start)) stress_start = -sig0(1:ntens)
    ! 4. back to the FE convention
    stress = -sig(1:ntens)
    ddsdde = dd(1:ntens, 1:ntens)
  end subroutine umat_core

  !> umat_core on npt points with the same PROPS (one point a column), in one call: each point's
  !> STRESS, STATEV, DDSDDE and status bit-identical to its own umat_core call (a refused point
  !> keeps its STRESS and STATEV, DDSDDE is the identity, and the others go on). The layout is
  !> checked once, the points converted into work arrays (the heap: one allocation each a
  !> call, whatever npt) and handed to the material in one call (hm_material:
  !> material_update_batch), which validates PROPS once and lets the model share what does not
  !> change between the points. One point, or no memory for the work arrays: umat_core point
  !> by point.
  pure subroutine umat_core_batch(stress, statev, ddsdde, dstran, props, ndi, nshr, status, &
                                  nsub_out, info_out)
    real(wp), intent(inout), contiguous :: stress(:, :)      !! STRESS (NTENS, npt), tension +
    real(wp), intent(inout), contiguous :: statev(:, :)      !! STATEV (NSTATV, npt)
    real(wp), intent(out), contiguous :: ddsdde(:, :, :)     !! DDSDDE (NTENS, NTENS, npt)
    real(wp), intent(in), contiguous :: dstran(:, :)         !! DSTRAN (NTENS, npt)
    real(wp), intent(in) :: props(:)                         !! PROPS, shared by all points
    integer, intent(in) :: ndi, nshr                         !! direct and shear components
    integer, intent(out) :: status(:)                        !! HM_OK or HM_ERR_*, per point
    !> sub-increments used and the details for the message, per point (as umat_core's)
    integer, intent(out), optional :: nsub_out(:)
    real(wp), intent(out), optional :: info_out(:, :)
    real(wp), allocatable :: sig(:, :), deps(:, :), dd(:, :, :), info(:, :), sig0(:, :)
    integer, allocatable :: nsub(:)
    real(wp) :: inf(4)
    integer :: ntens, npt, i, j, ierr, ns

    ntens = size(stress, 1)
    npt = size(stress, 2)
    if (npt < 1) return
    ! 1. layout (as umat_core, once for all points)
    if (.not. ((ntens == 4 .and. ndi == 3 .and. nshr == 1) .or. &
               (ntens == 6 .and. ndi == 3 .and. nshr == 3)) .or. &
        size(dstran, 1) /= ntens .or. size(ddsdde, 1) /= ntens .or. size(ddsdde, 2) /= ntens) then
      do i = 1, npt
        status(i) = HM_ERR_NTENS
        call identity(ddsdde(:, :, i))
        if (present(nsub_out)) nsub_out(i) = 0
        if (present(info_out)) info_out(:, i) = [real(ntens, wp), real(ndi, wp), &
                                                 real(nshr, wp), 0.0_wp]
      end do
      return
    end if
    ierr = 1
    ! (one point: nothing to share, and the work arrays would cost more than they save)
    if (npt > 1) allocate (sig(6, npt), stat=ierr)
    if (ierr == 0) allocate (deps(6, npt), stat=ierr)
    if (ierr == 0) allocate (dd(6, 6, npt), stat=ierr)
    if (ierr == 0) allocate (info(4, npt), stat=ierr)
    if (ierr == 0) allocate (sig0(6, npt), stat=ierr)
    if (ierr == 0) allocate (nsub(npt), stat=ierr)
    if (ierr /= 0) then
      do i = 1, npt
        call umat_core(stress(:, i), statev(:, i), ddsdde(:, :, i), dstran(:, i), props, ndi, &
                       nshr, ns, status(i), inf)
        if (present(nsub_out)) nsub_out(i) = ns
        if (present(info_out)) info_out(:, i) = inf
      end do
      return
    end if
    ! 2. tension positive -> compression positive (entries 5, 6 zeroed first, then those of the
    ! layout: copies of fixed length, a few vector moves, where one of length NTENS was a
    ! library call per point and per column)
    do i = 1, npt
      sig(5:6, i) = 0.0_wp
      deps(5:6, i) = 0.0_wp
      sig(1:ntens, i) = -stress(:, i)
      deps(1:ntens, i) = -dstran(:, i)
    end do
    ! 3. material
    call material_update_batch(props, statev, sig, deps, dd, nsub, status, info, sig0)
    if (present(nsub_out)) nsub_out(1:npt) = nsub
    if (present(info_out)) info_out(:, 1:npt) = info
    ! 4. back to the FE convention
    do i = 1, npt
      if (status(i) /= HM_OK) then
        call identity(ddsdde(:, :, i))
      else if (ntens == 4) then
        stress(1:4, i) = -sig(1:4, i)
        do j = 1, 4
          ddsdde(1:4, j, i) = dd(1:4, j, i)
        end do
      else
        stress(1:6, i) = -sig(1:6, i)
        do j = 1, 6
          ddsdde(1:6, j, i) = dd(1:6, j, i)
        end do
      end if
    end do
  end subroutine umat_core_batch

  !> DDSDDE of a refused call: the identity (on its leading square, whatever its shape).
  pure subroutine identity(ddsdde)
    real(wp), intent(out) :: ddsdde(:, :)  !! DDSDDE
    integer :: i
    ddsdde = 0.0_wp
    do i = 1, min(size(ddsdde, 1), size(ddsdde, 2))
      ddsdde(i, i) = 1.0_wp
    end do
  end subroutine identity

  !> Step 5: a recoverable failure asks for a cutback (PNEWDT in (0, 1), never raised);
  !> a fatal one prints a clear message on standard error and asks for a drastic cutback, so
  !> that the host stops the analysis at its minimum time increment.
  !> A host that passes no PNEWDT (a NULL pointer: Kratos GeoMechanics) cannot be asked for a
  !> cutback: every failure, recoverable or fatal, is then reported by the message alone, and
  !> the host sees a refused increment (STRESS and STATEV unchanged) as a step that does not
  !> converge. NOEL and NPT may be absent too (printed as 0).
  subroutine umat_report(status, info, props, cmname, noel, npt, pnewdt)
    integer, intent(in) :: status          !! HM_ERR_* code from umat_core
    real(wp), intent(in) :: info(4)        !! its details
    real(wp), intent(in) :: props(:)       !! PROPS
    character(len=*), intent(in) :: cmname !! material name (read up to 80 characters)
    integer, intent(in), optional :: noel, npt   !! element and integration point
    real(wp), intent(inout), optional :: pnewdt  !! time step ratio requested (1)
    real(wp) :: factor
    character(len=HM_MSG_LEN) :: msg
    integer :: el, pt

    el = 0
    pt = 0
    if (present(noel)) el = noel
    if (present(npt)) pt = npt
    if (hm_status_recoverable(status)) then
      factor = 0.5_wp
      if (status == HM_ERR_NONFINITE_STRAIN) factor = 0.25_wp
      if (status == HM_ERR_INCREMENT_TOO_LARGE .and. info(1) > 0.0_wp) then
        factor = max(0.1_wp, min(0.5_wp, 0.9_wp*info(2)/info(1)))
      end if
    else
      factor = PNEWDT_FATAL
    end if
    if (.not. hm_status_recoverable(status) .or. .not. present(pnewdt)) then
      msg = material_message(status, info, props)
      if (present(pnewdt)) then
        write (error_unit, '(a,a,a,i0,a,i0,a,a)') 'hmicro UMAT error (material ', &
          trim(printable_name(cmname)), ', element ', el, ', point ', pt, '): ', trim(msg)
      else
        write (error_unit, '(a,a,a,i0,a,i0,a,a,a)') 'hmicro UMAT error (material ', &
          trim(printable_name(cmname)), ', element ', el, ', point ', pt, '): ', trim(msg), &
          ' [increment refused; the host passed no PNEWDT, so no cutback could be asked]'
      end if
      flush (error_unit)
    end if
    if (present(pnewdt)) then
      if (pnewdt > 0.0_wp .and. pnewdt < 1.0_wp) factor = min(factor, pnewdt)
      pnewdt = factor
    end if
  end subroutine umat_report

  !> DDSDDE for a refused increment when the host cannot be asked for a cutback (no PNEWDT:
  !> Kratos): the tangent of a zero increment from STRESS and STATEV as they came in, computed
  !> on copies (they stay unchanged), so that the host's next Newton iteration and its own step
  !> cut start from the material's stiffness rather than from the identity of umat_core's
  !> refusal. Left as it is if that fails too.
  subroutine umat_refused_tangent(stress, statev, ddsdde, props, ndi, nshr)
    real(wp), intent(in) :: stress(:)       !! STRESS (Pa), as it came in
    real(wp), intent(in) :: statev(:)       !! STATEV, as it came in
    real(wp), intent(inout) :: ddsdde(:, :) !! DDSDDE (Pa): the zero-increment tangent
    real(wp), intent(in) :: props(:)        !! PROPS
    integer, intent(in) :: ndi, nshr        !! layout
    real(wp) :: s(size(stress)), de(size(stress)), dd(size(ddsdde, 1), size(ddsdde, 2)), info(4)
    real(wp), allocatable :: sv(:)          ! state copy on the heap: stack independent of NSTATV
    integer :: status, nsub

    s = stress
    de = 0.0_wp
    allocate (sv, source=statev)
    call umat_core(s, sv, dd, de, props, ndi, nshr, nsub, status, info)
    if (status == HM_OK) ddsdde = dd
  end subroutine umat_refused_tangent

  !> CMNAME as far as its first NUL or other non-printable character, and never beyond its
  !> hidden length nor beyond 80 characters (the Abaqus length). Hosts that are C or C++
  !> (OOFEM, in-house codes) pass a NUL-terminated name in a buffer whose tail is whatever was
  !> in memory; Abaqus and CalculiX pad with blanks; a host that passes a shorter hidden length
  !> (or a single character, as Kratos does) is read no further than that length.
  pure function printable_name(cmname) result(name)
    character(len=*), intent(in) :: cmname
    character(len=80) :: name
    integer :: i, c, n

    name = ' '
    n = max(0, min(len(cmname), len(name)))
    do i = 1, n
      c = iachar(cmname(i:i))
      if (c < 32 .or. c > 126) exit
      name(i:i) = cmname(i:i)
    end do
  end function printable_name

end module hm_umat
