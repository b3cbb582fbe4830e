#!/bin/sh
# Builds consumer.c against an installed Opal SDK with pkg-config only (no CMake):
#   PKG_CONFIG_PATH=<prefix>/<libdir>/pkgconfig ./build_with_pkgconfig.sh [output]
# CC (default cc) and CFLAGS are honoured.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
out=${1:-consumer}
cc=${CC:-cc}
cflags=$(pkg-config --cflags opal)
libs=$(pkg-config --libs opal)
# shellcheck disable=SC2086 # pkg-config output is a list of flags
"$cc" -std=c99 -Wall -Wextra -pedantic -Werror ${CFLAGS:-} $cflags -o "$out" "$here/consumer.c" $libs
echo "built $out with: $cc $cflags $libs"
