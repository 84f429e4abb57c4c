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
# the kernel's sources in their dependency order: meson.build's kernel_sources (one list for
# every build), then the UDSM entry
src=()
while IFS= read -r f; do
  src+=("$root/$f")
done < <(sed -n "/^kernel_sources = files(/,/^)/s/^ *'\(fortran\/[^']*\.f90\)',*/\1/p" "$root/meson.build")
src+=("$root/fortran/abi/hm_udsm.f90")
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
# -static: no libgfortran DLL needed beside it; the .def file lists the exported names
(cd "$tmp" && "$FC" -O2 -std=f2008 -frecursive -Wno-unused-dummy-argument -shared -static \
   -o "$tmp/out.dll" "${src[@]}" "$here/hmicro_udsm.def")
mv "$tmp/out.dll" "$out"
echo "$out"
