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
for f in hm_kinds hm_status hm_substep hm_sphere hm_props hm_state hm_directions hm_hexagon \
         hm_hmodel hm_contact hm_microdir hm_material hm_umat umat hm_udsm; do
  src+=("$root/fortran/$f.f90")
done
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
# -static: no libgfortran DLL needed beside it; the .def file lists the exported names
(cd "$tmp" && "$FC" -O2 -std=f2008 -frecursive -Wno-unused-dummy-argument -shared -static \
   -o "$tmp/out.dll" "${src[@]}" "$here/hmicro_udsm.def")
mv "$tmp/out.dll" "$out"
echo "$out"
