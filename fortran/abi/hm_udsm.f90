!> PLAXIS-format user-defined soil model (UDSM) entry: User_Mod, GetParamCount,
!> GetStateVarCount and the PLAXIS interface's naming routines, over the same kernel as the
!> UMAT (hm_umat:umat_core). No physics here: only the PLAXIS conventions.
!>
!> Conventions converted in this file, and nowhere else:
!>   - PLAXIS Voigt order xx, yy, zz, xy, yz, zx (stress Sig and strain dEps; Kratos uses the
!>     same order) <-> UMAT order 11, 22, 33, 12, 13, 23: components 5 and 6 swap;
!>   - shear strains are engineering (gamma) on both sides: no factor;
!>   - sign: PLAXIS stresses and strains are tension (extension) positive, as in the UMAT: no
!>     change of sign (the UMAT layer turns them to the models' compression-positive one);
!>   - PLAXIS 2D (plane strain) is the x-y plane, z out of plane; the H-model's plane 1-2 is
!>     that x-y plane. All six components are always passed (NTENS = 6).
!>   - D(6,6) is written in Fortran (column) order, as a Fortran UDSM does (Kratos:
!>     HS_FORTRAN_UDSM = true).
!>
!> Model numbers: iMod = 1 is the H-microdirectional model (2D), iMod = 2 the microdirectional
!> model (3D). The parameters are the UMAT's PROPS, PROPS(1) = MODEL included, so that one
!> parameter list serves both entries; PROPS(1) must equal iMod.
!>
!> IDTask semantics (PLAXIS UDSM):
!>   1 initialise the state variables StVar0 from Sig0 (the kernel's first call, with a zero
!>     increment); a state already built (INIT /= 0) is left as it is;
!>   2 stresses Sig and state StVar at the end of the increment dEps from Sig0, StVar0;
!>   3 the material stiffness D: the kernel's consistent tangent over the increment dEps
!>     (computed on copies: Sig0 and StVar0 are not changed);
!>   4 nStat, the number of state variables, from PROPS;
!>   5 matrix attributes: NonSym = 1, iStrsDep = 1, iTimeDep = 0, iTang = 1;
!>   6 the elastic D: the tangent of a zero increment from Sig0, StVar0.
!> Failures: a refused increment leaves Sig = Sig0 and StVar = StVar0. A recoverable refusal
!> (increment too large, no convergence of a hexagon) prints the kernel's message and sets
!> iAbort = 0, so that the host sees a step that does not converge and can cut it back (a UDSM
!> has no PNEWDT); a fatal one (bad parameters, state, layout, undrained request) prints the
!> message and sets iAbort = 1. StVar0/StVar may be NULL where nStat is 0 (Kratos passes NULL
!> for IDTask 4 and 5).
module hm_udsm
  use hm_kinds, only: wp
  use hm_status, only: HM_OK, HM_ERR_BAD_MODEL, hm_status_recoverable
  use hm_checks, only: S_INIT, PROP_NAME_LEN, PROP_UNIT_LEN, PROP_DESC_LEN, STATE_NAME_LEN, &
                       STATE_UNIT_LEN, STATE_DESC_LEN
  use hm_contract, only: model_info
  use hm_material, only: material_nstatv, material_message, material_info, material_prop_info, &
                         material_state_info, HM_MSG_LEN
  use hm_umat, only: umat_core
  use, intrinsic :: iso_fortran_env, only: error_unit
  implicit none
  private

  integer, parameter :: PERM(6) = [1, 2, 3, 4, 6, 5]  !! PLAXIS <-> UMAT component order
  !> PLAXIS model numbers 1 .. N_MODELS are the kernel's model ids [choice: PLAXIS numbers
  !> models from 1, so MODEL = 0, isotropic linear elasticity, is not offered: PLAXIS has its own]
  integer, parameter :: N_MODELS = 2

  public :: udsm_user_mod, udsm_user_mod_c, udsm_param_count, udsm_statevar_count, udsm_model_count
  public :: udsm_model_name, udsm_param_name, udsm_param_unit, udsm_statevar_name
  public :: udsm_statevar_unit, udsm_put_string

contains

  !> User_Mod with the PLAXIS argument list (all by reference).
  subroutine udsm_user_mod(idtask, imod, isundr, istep, iter, iel, int, x, y, z, time0, dtime, &
                           props, sig0, swp0, stvar0, deps, d, bulkw, sig, swp, stvar, ipl, &
                           nstat, nonsym, istrsdep, itimedep, itang, iprjdir, iprjlen, iabort)
    integer, intent(in) :: idtask            !! task 1-6
    integer, intent(in) :: imod              !! model number (1 or 2)
    integer, intent(in) :: isundr            !! 1: undrained (PLAXIS water); refused
    integer, intent(in) :: istep, iter       !! step and iteration (unused)
    integer, intent(in) :: iel, int          !! element and integration point (messages)
    real(wp), intent(in) :: x, y, z          !! point coordinates (m, unused)
    real(wp), intent(in) :: time0, dtime     !! time and its increment (s, unused)
    real(wp), intent(in) :: props(*)         !! the UMAT PROPS, GetParamCount entries
    real(wp), intent(in) :: sig0(6)          !! stress at the start (Pa), tension positive
    real(wp), intent(in) :: swp0             !! excess pore pressure at the start (Pa)
    real(wp), intent(inout), optional :: stvar0(*)  !! state at the start (written by task 1)
    real(wp), intent(in) :: deps(6)          !! strain increment (1), engineering shear
    real(wp), intent(inout) :: d(6, 6)       !! stiffness (Pa), tasks 3 and 6
    real(wp), intent(inout) :: bulkw         !! bulk modulus of water (Pa, unused)
    real(wp), intent(inout) :: sig(6)        !! stress at the end (Pa), task 2
    real(wp), intent(inout) :: swp           !! excess pore pressure at the end (Pa)
    real(wp), intent(inout), optional :: stvar(*)   !! state at the end, task 2
    integer, intent(inout) :: ipl            !! 0 elastic, 1 some contacts sliding
    integer, intent(inout) :: nstat          !! number of state variables (task 4 output)
    integer, intent(inout) :: nonsym, istrsdep, itimedep, itang  !! task 5 output
    integer, intent(in) :: iprjdir(*), iprjlen  !! project directory (unused)
    integer, intent(inout) :: iabort         !! 0 ok, 1 abort the calculation
    real(wp) :: s(6), de(6), dd(6, 6), info(4)
    integer :: np, n, status, nsub
    type(model_info) :: mi

    iabort = 0
    np = nprops_host(imod)
    if (np == 0) then
      call report(HM_ERR_BAD_MODEL, [real(imod, wp), 0.0_wp, 0.0_wp, 0.0_wp], props(1:1), &
                  idtask, iel, int, iabort)
      return
    end if
    if (nint(props(1)) /= imod) then
      call report(HM_ERR_BAD_MODEL, [props(1), 0.0_wp, 0.0_wp, 0.0_wp], props(1:np), idtask, &
                  iel, int, iabort)
      return
    end if
    select case (idtask)
    case (1)
      if (nstat <= 0 .or. .not. present(stvar0)) return
      ! a state already built (INIT set: a later phase, a restart) is left as it is
      if (stvar0(S_INIT) /= 0.0_wp) then
        if (present(stvar)) stvar(1:nstat) = stvar0(1:nstat)
        return
      end if
      s = sig0(PERM)
      de = 0.0_wp
      call umat_core(s, stvar0(1:nstat), dd, de, props(1:np), 3, 3, nsub, status, info)
      if (status /= HM_OK) then
        call report(status, info, props(1:np), idtask, iel, int, iabort)
      else if (present(stvar)) then
        stvar(1:nstat) = stvar0(1:nstat)
      end if
    case (2)
      sig = sig0
      swp = swp0
      if (.not. (present(stvar0) .and. present(stvar)) .or. nstat <= 0) then
        call no_state(sig0, props(1:np), idtask, iel, int, iabort)
        return
      end if
      if (isundr /= 0) then
        write (error_unit, '(a,i0,a,i0,a)') 'hmicro UDSM error (element ', iel, ', point ', int, &
          '): undrained analysis through PLAXIS water (IsUndr = 1) is not supported; use a ' // &
          'drained material with the host''s own pore-water coupling'
        flush (error_unit)
        iabort = 1
        return
      end if
      stvar(1:nstat) = stvar0(1:nstat)
      s = sig0(PERM)
      de = deps(PERM)
      call umat_core(s, stvar(1:nstat), dd, de, props(1:np), 3, 3, nsub, status, info)
      if (status /= HM_OK) then
        stvar(1:nstat) = stvar0(1:nstat)
        call report(status, info, props(1:np), idtask, iel, int, iabort)
        return
      end if
      sig = s(PERM)
      ipl = 0
      mi = material_info(imod)
      n = mi%islide
      if (n > 0 .and. n <= nstat) then
        if (stvar(n) > 0.0_wp) ipl = 1
      end if
    case (3, 6)
      if (.not. present(stvar0) .or. nstat <= 0) then
        call no_state(sig0, props(1:np), idtask, iel, int, iabort)
        return
      end if
      de = 0.0_wp
      if (idtask == 3) de = deps(PERM)
      call tangent(sig0, stvar0(1:nstat), de, props(1:np), dd, status, info)
      if (status /= HM_OK .and. idtask == 3) then
        ! the increment is refused (task 2 reports it): the tangent of a zero increment
        de = 0.0_wp
        call tangent(sig0, stvar0(1:nstat), de, props(1:np), dd, status, info)
      end if
      if (status /= HM_OK) then
        call report(status, info, props(1:np), idtask, iel, int, iabort)
        return
      end if
      d = dd(PERM, PERM)
    case (4)
      call material_nstatv(props(1:np), n, status, info)
      if (status /= HM_OK) then
        call report(status, info, props(1:np), idtask, iel, int, iabort)
        return
      end if
      nstat = n
    case (5)
      nonsym = 1
      istrsdep = 1
      itimedep = 0
      itang = 1
    case default
      write (error_unit, '(a,i0,a)') 'hmicro UDSM error: IDTask = ', idtask, &
        ' is not a PLAXIS task (1-6)'
      flush (error_unit)
      iabort = 1
    end select
  end subroutine udsm_user_mod

  !> udsm_user_mod with StVar0 and StVar as C pointers (NULL: absent), for the exported names.
  subroutine udsm_user_mod_c(idtask, imod, isundr, istep, iter, iel, int, x, y, z, time0, &
                             dtime, props, sig0, swp0, stvar0, deps, d, bulkw, sig, swp, &
                             stvar, ipl, nstat, nonsym, istrsdep, itimedep, itang, iprjdir, &
                             iprjlen, iabort)
    use, intrinsic :: iso_c_binding, only: c_ptr, c_associated, c_f_pointer
    integer, intent(in) :: idtask, imod, isundr, istep, iter, iel, int  !! as udsm_user_mod
    real(wp), intent(in) :: x, y, z, time0, dtime, props(*), sig0(6), swp0, deps(6)  !! idem
    type(c_ptr), intent(in) :: stvar0, stvar  !! double* or NULL
    real(wp), intent(inout) :: d(6, 6), bulkw, sig(6), swp  !! idem
    integer, intent(inout) :: ipl, nstat, nonsym, istrsdep, itimedep, itang, iabort  !! idem
    integer, intent(in) :: iprjdir(*), iprjlen  !! idem
    real(wp), pointer :: sv0(:), sv(:)
    integer :: n

    n = max(nstat, 0)
    if (c_associated(stvar0) .and. c_associated(stvar)) then
      call c_f_pointer(stvar0, sv0, [n])
      call c_f_pointer(stvar, sv, [n])
      call udsm_user_mod(idtask, imod, isundr, istep, iter, iel, int, x, y, z, time0, dtime, &
                         props, sig0, swp0, sv0, deps, d, bulkw, sig, swp, sv, ipl, nstat, &
                         nonsym, istrsdep, itimedep, itang, iprjdir, iprjlen, iabort)
    else if (c_associated(stvar0)) then
      call c_f_pointer(stvar0, sv0, [n])
      call udsm_user_mod(idtask, imod, isundr, istep, iter, iel, int, x, y, z, time0, dtime, &
                         props, sig0, swp0, stvar0=sv0, deps=deps, d=d, bulkw=bulkw, sig=sig, &
                         swp=swp, ipl=ipl, nstat=nstat, nonsym=nonsym, istrsdep=istrsdep, &
                         itimedep=itimedep, itang=itang, iprjdir=iprjdir, iprjlen=iprjlen, &
                         iabort=iabort)
    else
      call udsm_user_mod(idtask, imod, isundr, istep, iter, iel, int, x, y, z, time0, dtime, &
                         props, sig0, swp0, deps=deps, d=d, bulkw=bulkw, sig=sig, swp=swp, &
                         ipl=ipl, nstat=nstat, nonsym=nonsym, istrsdep=istrsdep, &
                         itimedep=itimedep, itang=itang, iprjdir=iprjdir, iprjlen=iprjlen, &
                         iabort=iabort)
    end if
  end subroutine udsm_user_mod_c

  !> The kernel's tangent for the increment de (UMAT order) from sig0 (PLAXIS order), on copies.
  subroutine tangent(sig0, stvar0, de, props, dd, status, info)
    real(wp), intent(in) :: sig0(6)      !! stress (Pa), PLAXIS order
    real(wp), intent(in) :: stvar0(:)    !! state
    real(wp), intent(in) :: de(6)        !! increment (1), UMAT order
    real(wp), intent(in) :: props(:)     !! PROPS
    real(wp), intent(out) :: dd(6, 6)    !! tangent (Pa), UMAT order
    integer, intent(out) :: status       !! HM_OK or HM_ERR_*
    real(wp), intent(out) :: info(4)     !! message details
    real(wp) :: s(6)
    real(wp), allocatable :: sv(:)   ! the state copy on the heap: stack use independent of NSTATV
    integer :: nsub

    s = sig0(PERM)
    allocate (sv, source=stvar0)
    call umat_core(s, sv, dd, de, props, 3, 3, nsub, status, info)
  end subroutine tangent

  !> No state array (NULL, or nStat = 0) where one is needed: the kernel's own NSTATV refusal.
  subroutine no_state(sig0, props, idtask, iel, int, iabort)
    real(wp), intent(in) :: sig0(6)      !! stress (Pa), PLAXIS order
    real(wp), intent(in) :: props(:)     !! PROPS
    integer, intent(in) :: idtask, iel, int  !! task, element, point
    integer, intent(inout) :: iabort     !! set to 1
    real(wp) :: s(6), de(6), dd(6, 6), info(4), none(0)
    integer :: status, nsub

    s = sig0(PERM)
    de = 0.0_wp
    call umat_core(s, none, dd, de, props, 3, 3, nsub, status, info)
    call report(status, info, props, idtask, iel, int, iabort)
    iabort = 1
  end subroutine no_state

  !> The kernel's message for a failure, on standard error; iAbort = 1 unless recoverable.
  subroutine report(status, info, props, idtask, iel, int, iabort)
    integer, intent(in) :: status        !! HM_ERR_* code
    real(wp), intent(in) :: info(4)      !! its details
    real(wp), intent(in) :: props(:)     !! PROPS
    integer, intent(in) :: idtask, iel, int  !! task, element, point
    integer, intent(inout) :: iabort     !! set to 1 on a fatal failure
    character(len=HM_MSG_LEN) :: msg

    msg = material_message(status, info, props)
    write (error_unit, '(a,i0,a,i0,a,i0,a,a)') 'hmicro UDSM error (IDTask ', idtask, &
      ', element ', iel, ', point ', int, '): ', trim(msg)
    flush (error_unit)
    if (.not. hm_status_recoverable(status)) iabort = 1
  end subroutine report

  !> GetParamCount: PROPS entries of model iMod (0 for an unknown model).
  subroutine udsm_param_count(imod, nparam)
    integer, intent(in) :: imod     !! model number
    integer, intent(out) :: nparam  !! number of parameters
    nparam = nprops_host(imod)
  end subroutine udsm_param_count

  !> GetStateVarCount: the named header of the state (its per-direction blocks follow; the
  !> full count depends on NDIR in PROPS and is given by User_Mod, IDTask 4).
  subroutine udsm_statevar_count(imod, nvar)
    integer, intent(in) :: imod   !! model number
    integer, intent(out) :: nvar  !! number of named state variables
    type(model_info) :: mi
    nvar = 0
    mi = material_info(imod)
    if (imod >= 1 .and. imod <= N_MODELS) nvar = max(0, mi%nheader)
  end subroutine udsm_statevar_count

  !> GetModelCount: the largest model number.
  subroutine udsm_model_count(nmod)
    integer, intent(out) :: nmod  !! number of models
    nmod = N_MODELS
  end subroutine udsm_model_count

  !> PROPS entries of PLAXIS model iMod (its fixed parameter table), 0 for a number not in use.
  pure integer function nprops_host(imod)
    integer, intent(in) :: imod   !! model number
    type(model_info) :: mi
    nprops_host = 0
    mi = material_info(imod)
    if (imod >= 1 .and. imod <= N_MODELS) nprops_host = max(0, mi%nprops_host)
  end function nprops_host

  !> PLAXIS strings: the first character holds the length (a Pascal string), in a buffer
  !> of 255 characters (PLAXIS' Character*255), written no further.
  pure function pascal(text) result(out)
    character(len=*), intent(in) :: text   !! the text
    character(len=255) :: out
    integer :: n
    n = min(len_trim(text), 254)
    out = achar(n) // text(1:n)
  end function pascal

  !> GetModelName for model iMod.
  pure function udsm_model_name(imod) result(name)
    integer, intent(in) :: imod              !! model number
    character(len=255) :: name
    type(model_info) :: mi
    name = pascal('not in use')
    mi = material_info(imod)
    if (imod >= 1 .and. imod <= N_MODELS) name = pascal('hmicro '//trim(mi%title))
  end function udsm_model_name

  !> GetParamName: the PROPS name.
  pure function udsm_param_name(imod, iparam) result(name)
    integer, intent(in) :: imod, iparam      !! model and parameter numbers
    character(len=255) :: name
    character(len=PROP_NAME_LEN) :: pname
    character(len=PROP_UNIT_LEN) :: punit
    character(len=PROP_DESC_LEN) :: pdesc
    call material_prop_info(imod, iparam, pname, punit, pdesc)
    name = pascal(pname)
  end function udsm_param_name

  !> GetParamUnit: the PROPS unit.
  pure function udsm_param_unit(imod, iparam) result(unit)
    integer, intent(in) :: imod, iparam      !! model and parameter numbers
    character(len=255) :: unit
    character(len=PROP_NAME_LEN) :: pname
    character(len=PROP_UNIT_LEN) :: punit
    character(len=PROP_DESC_LEN) :: pdesc
    call material_prop_info(imod, iparam, pname, punit, pdesc)
    unit = pascal(punit)
  end function udsm_param_unit

  !> GetStateVarName: the name of a header variable.
  pure function udsm_statevar_name(imod, ivar) result(name)
    integer, intent(in) :: imod, ivar        !! model and state variable numbers
    character(len=255) :: name
    character(len=STATE_NAME_LEN) :: sname
    character(len=STATE_UNIT_LEN) :: sunit
    character(len=STATE_DESC_LEN) :: sdesc
    call material_state_info(imod, ivar, 1, 1, sname, sunit, sdesc)
    name = pascal(sname)
  end function udsm_statevar_name

  !> GetStateVarUnit: the header variables are dimensionless (counts, ratios, strains).
  pure function udsm_statevar_unit(imod, ivar) result(unit)
    integer, intent(in) :: imod, ivar        !! model and state variable numbers
    character(len=255) :: unit
    unit = pascal('-')
    if (imod < 0 .or. ivar < 0) unit = pascal('')
  end function udsm_statevar_unit

  !> A Fortran string into a PLAXIS Character*255 buffer passed as char[255] (blank padded).
  pure subroutine udsm_put_string(t, buf)
    use, intrinsic :: iso_c_binding, only: c_char
    character(len=*), intent(in) :: t                  !! the text
    character(kind=c_char), intent(out) :: buf(255)    !! PLAXIS string (Character*255)
    character(len=255) :: p
    integer :: i
    p = t
    do i = 1, 255
      buf(i) = p(i:i)
    end do
  end subroutine udsm_put_string

end module hm_udsm

! ---------------------------------------------------------------------------------------------
! Exported names. Kratos (Linux) looks up user_mod / user_mod_, getparamcount /
! getparamcount_ and getstatevarcount; PLAXIS (Windows) looks up User_Mod, GetParamCount, ...
! (an ifort DLL exports them in upper case). The lower-case names are defined here, one
! procedure per name; the mixed- and upper-case spellings are aliases made by the linker
! (meson.build: --defsym), because gfortran compares binding labels without regard to case.
! Each is a call of the module routine, with the argument list of PLAXIS (by reference).
! ---------------------------------------------------------------------------------------------

!> User_Mod exported as user_mod.
subroutine udsm_export_user_mod(idtask, imod, isundr, istep, iter, iel, int, x, y, z, time0, &
    dtime, props, sig0, swp0, stvar0, deps, d, bulkw, sig, swp, stvar, ipl, nstat, nonsym, &
    istrsdep, itimedep, itang, iprjdir, iprjlen, iabort) &
    bind(C, name='user_mod')
  use, intrinsic :: iso_c_binding, only: c_int, c_double, c_ptr
  use hm_udsm, only: udsm_user_mod_c
  implicit none
  integer(c_int), intent(in) :: idtask, imod, isundr, istep, iter, iel, int  !! see udsm_user_mod
  real(c_double), intent(in) :: x, y, z, time0, dtime, props(*), sig0(6), swp0, deps(6)  !! idem
  type(c_ptr), value :: stvar0, stvar      !! double*, NULL allowed where nStat = 0
  real(c_double), intent(inout) :: d(6, 6), bulkw, sig(6), swp  !! idem
  integer(c_int), intent(inout) :: ipl, nstat, nonsym, istrsdep, itimedep, itang, iabort  !! idem
  integer(c_int), intent(in) :: iprjdir(*), iprjlen  !! idem
  call udsm_user_mod_c(idtask, imod, isundr, istep, iter, iel, int, x, y, z, time0, dtime, &
                       props, sig0, swp0, stvar0, deps, d, bulkw, sig, swp, stvar, ipl, &
                       nstat, nonsym, istrsdep, itimedep, itang, iprjdir, iprjlen, iabort)
end subroutine udsm_export_user_mod

!> User_Mod exported as user_mod_.
subroutine udsm_export_user_mod_u(idtask, imod, isundr, istep, iter, iel, int, x, y, z, time0, &
    dtime, props, sig0, swp0, stvar0, deps, d, bulkw, sig, swp, stvar, ipl, nstat, nonsym, &
    istrsdep, itimedep, itang, iprjdir, iprjlen, iabort) &
    bind(C, name='user_mod_')
  use, intrinsic :: iso_c_binding, only: c_int, c_double, c_ptr
  use hm_udsm, only: udsm_user_mod_c
  implicit none
  integer(c_int), intent(in) :: idtask, imod, isundr, istep, iter, iel, int  !! see udsm_user_mod
  real(c_double), intent(in) :: x, y, z, time0, dtime, props(*), sig0(6), swp0, deps(6)  !! idem
  type(c_ptr), value :: stvar0, stvar      !! double*, NULL allowed where nStat = 0
  real(c_double), intent(inout) :: d(6, 6), bulkw, sig(6), swp  !! idem
  integer(c_int), intent(inout) :: ipl, nstat, nonsym, istrsdep, itimedep, itang, iabort  !! idem
  integer(c_int), intent(in) :: iprjdir(*), iprjlen  !! idem
  call udsm_user_mod_c(idtask, imod, isundr, istep, iter, iel, int, x, y, z, time0, dtime, &
                       props, sig0, swp0, stvar0, deps, d, bulkw, sig, swp, stvar, ipl, &
                       nstat, nonsym, istrsdep, itimedep, itang, iprjdir, iprjlen, iabort)
end subroutine udsm_export_user_mod_u

subroutine udsm_export_getparamcount(imod, nparam) bind(C, name='getparamcount')
  use, intrinsic :: iso_c_binding, only: c_int
  use hm_udsm, only: udsm_param_count
  implicit none
  integer(c_int), intent(in) :: imod     !! model number
  integer(c_int), intent(out) :: nparam  !! parameters
  call udsm_param_count(imod, nparam)
end subroutine udsm_export_getparamcount

subroutine udsm_export_getparamcount_u(imod, nparam) bind(C, name='getparamcount_')
  use, intrinsic :: iso_c_binding, only: c_int
  use hm_udsm, only: udsm_param_count
  implicit none
  integer(c_int), intent(in) :: imod     !! model number
  integer(c_int), intent(out) :: nparam  !! parameters
  call udsm_param_count(imod, nparam)
end subroutine udsm_export_getparamcount_u

subroutine udsm_export_getstatevarcount(imod, nvar) bind(C, name='getstatevarcount')
  use, intrinsic :: iso_c_binding, only: c_int
  use hm_udsm, only: udsm_statevar_count
  implicit none
  integer(c_int), intent(in) :: imod   !! model number
  integer(c_int), intent(out) :: nvar  !! named state variables
  call udsm_statevar_count(imod, nvar)
end subroutine udsm_export_getstatevarcount

subroutine udsm_export_getstatevarcount_u(imod, nvar) bind(C, name='getstatevarcount_')
  use, intrinsic :: iso_c_binding, only: c_int
  use hm_udsm, only: udsm_statevar_count
  implicit none
  integer(c_int), intent(in) :: imod   !! model number
  integer(c_int), intent(out) :: nvar  !! named state variables
  call udsm_statevar_count(imod, nvar)
end subroutine udsm_export_getstatevarcount_u

subroutine udsm_export_getmodelcount(nmod) bind(C, name='getmodelcount')
  use, intrinsic :: iso_c_binding, only: c_int
  use hm_udsm, only: udsm_model_count
  implicit none
  integer(c_int), intent(out) :: nmod  !! number of models
  call udsm_model_count(nmod)
end subroutine udsm_export_getmodelcount

subroutine udsm_export_getmodelname(imod, buf) bind(C, name='getmodelname')
  use, intrinsic :: iso_c_binding, only: c_char, c_int
  use hm_udsm, only: udsm_model_name, udsm_put_string
  implicit none
  integer(c_int), intent(in) :: imod  !! model number
  character(kind=c_char), intent(inout) :: buf(255)  !! PLAXIS string (Character*255)
  call udsm_put_string(udsm_model_name(imod), buf)
end subroutine udsm_export_getmodelname

subroutine udsm_export_getparamname(imod, i1, buf) bind(C, name='getparamname')
  use, intrinsic :: iso_c_binding, only: c_char, c_int
  use hm_udsm, only: udsm_param_name, udsm_put_string
  implicit none
  integer(c_int), intent(in) :: imod  !! model number
  integer(c_int), intent(in) :: i1    !! parameter or state variable number
  character(kind=c_char), intent(inout) :: buf(255)  !! PLAXIS string (Character*255)
  call udsm_put_string(udsm_param_name(imod, i1), buf)
end subroutine udsm_export_getparamname

subroutine udsm_export_getparamunit(imod, i1, buf) bind(C, name='getparamunit')
  use, intrinsic :: iso_c_binding, only: c_char, c_int
  use hm_udsm, only: udsm_param_unit, udsm_put_string
  implicit none
  integer(c_int), intent(in) :: imod  !! model number
  integer(c_int), intent(in) :: i1    !! parameter or state variable number
  character(kind=c_char), intent(inout) :: buf(255)  !! PLAXIS string (Character*255)
  call udsm_put_string(udsm_param_unit(imod, i1), buf)
end subroutine udsm_export_getparamunit

subroutine udsm_export_getstatevarname(imod, i1, buf) bind(C, name='getstatevarname')
  use, intrinsic :: iso_c_binding, only: c_char, c_int
  use hm_udsm, only: udsm_statevar_name, udsm_put_string
  implicit none
  integer(c_int), intent(in) :: imod  !! model number
  integer(c_int), intent(in) :: i1    !! parameter or state variable number
  character(kind=c_char), intent(inout) :: buf(255)  !! PLAXIS string (Character*255)
  call udsm_put_string(udsm_statevar_name(imod, i1), buf)
end subroutine udsm_export_getstatevarname

subroutine udsm_export_getstatevarunit(imod, i1, buf) bind(C, name='getstatevarunit')
  use, intrinsic :: iso_c_binding, only: c_char, c_int
  use hm_udsm, only: udsm_statevar_unit, udsm_put_string
  implicit none
  integer(c_int), intent(in) :: imod  !! model number
  integer(c_int), intent(in) :: i1    !! parameter or state variable number
  character(kind=c_char), intent(inout) :: buf(255)  !! PLAXIS string (Character*255)
  call udsm_put_string(udsm_statevar_unit(imod, i1), buf)
end subroutine udsm_export_getstatevarunit
