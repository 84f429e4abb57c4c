#!/usr/bin/env bash
# Build hmicro_udsm.dll, the PLAXIS UDSM (64-bit Windows), with gfortran from MinGW-w64:
# on Linux with Debian's cross compiler (apt-get install gfortran-mingw-w64-x86-64-win32), or
# on Windows in an MSYS2 MinGW64 shell (pacman -S mingw-w64-x86_64-gcc-fortran; FC=gfortran).
# Usage: examples/plaxis/build_dll.sh [output.dll]      (docs/hosts/plaxis.md)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="${1:-hmicro_udsm.dll}"
FC="${FC:-x86_64-w64-mingw32-gfortran}"
src=()
for f in core/hm_kinds core/hm_status core/hm_substep rules/hm_sphere material/hm_props \
         material/hm_state rules/hm_circle models/hmodel/hmod_hexagon models/hmodel/hmod_physics \
         models/microdir/mdir_contact models/microdir/mdir_physics material/hm_material \
         abi/hm_umat abi/umat abi/hm_udsm; do
  src+=("$root/fortran/$f.f90")
done
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
# -static: no libgfortran DLL needed beside it; the .def file lists the exported names
(cd "$tmp" && "$FC" -O2 -std=f2008 -frecursive -Wno-unused-dummy-argument -shared -static \
   -o "$tmp/out.dll" "${src[@]}" "$here/hmicro_udsm.def")
mv "$tmp/out.dll" "$out"
echo "$out"
