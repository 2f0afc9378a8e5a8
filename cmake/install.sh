#!/usr/bin/env bash
# Installs the nspfem C API for C, C++ and Fortran hosts:
#
#   cargo build --release --lib
#   cmake/install.sh PREFIX [LIB_DIR]
#
# lays out
#   PREFIX/lib/libnspfem.so, PREFIX/lib/libnspfem.a (when built)
#   PREFIX/include/nspfem.h, PREFIX/include/nspfem.f90 (Fortran module source)
#   PREFIX/lib/cmake/nspfem/nspfemConfig.cmake, nspfemConfigVersion.cmake
#     (find_package(nspfem) gives the imported target nspfem::nspfem)
#   PREFIX/lib/pkgconfig/nspfem.pc
#
# LIB_DIR is where cargo put the libraries (default: target/release).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
if [ $# -lt 1 ]; then
  echo "usage: $0 PREFIX [LIB_DIR]" >&2
  exit 2
fi
mkdir -p "$1"
prefix=$(cd "$1" && pwd)
libdir=${2:-$root/target/release}
version=$(sed -n 's/^version *= *"\([^"]*\)".*/\1/p' "$root/Cargo.toml" | head -n 1)
[ -n "$version" ] || { echo "install: no version in Cargo.toml" >&2; exit 1; }
[ -f "$libdir/libnspfem.so" ] || {
  echo "install: $libdir/libnspfem.so not found; run cargo build --release --lib" >&2
  exit 1
}

install -d "$prefix/lib" "$prefix/include" "$prefix/lib/cmake/nspfem" "$prefix/lib/pkgconfig"
install -m 755 "$libdir/libnspfem.so" "$prefix/lib/"
if [ -f "$libdir/libnspfem.a" ]; then
  install -m 644 "$libdir/libnspfem.a" "$prefix/lib/"
fi
install -m 644 "$root/include/nspfem.h" "$root/include/nspfem.f90" "$prefix/include/"
subst() { sed -e "s|@VERSION@|$version|g" -e "s|@PREFIX@|$prefix|g" "$1" > "$2"; }
subst "$here/nspfemConfig.cmake.in" "$prefix/lib/cmake/nspfem/nspfemConfig.cmake"
subst "$here/nspfemConfigVersion.cmake.in" "$prefix/lib/cmake/nspfem/nspfemConfigVersion.cmake"
if [ -f "$here/nspfemMFront.cmake" ]; then
  install -m 644 "$here/nspfemMFront.cmake" "$prefix/lib/cmake/nspfem/"
fi
subst "$here/nspfem.pc.in" "$prefix/lib/pkgconfig/nspfem.pc"
echo "nspfem $version installed in $prefix"
