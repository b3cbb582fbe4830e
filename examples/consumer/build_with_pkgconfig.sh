#!/bin/sh
# Builds consumer.c (package opal) or reference_consumer.c (package opal-reference) against an
# installed Opal SDK with pkg-config only (no CMake):
#   PKG_CONFIG_PATH=<prefix>/<libdir>/pkgconfig ./build_with_pkgconfig.sh [output] [consumer|reference_consumer]
# CC (default cc) and CFLAGS are honoured.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
out=${1:-consumer}
program=${2:-consumer}
case "$program" in
    consumer) package=opal; extra_libs= ;;
    reference_consumer) package=opal-reference; extra_libs=-lm ;;
    *) echo "unknown program $program (consumer or reference_consumer)" >&2; exit 2 ;;
esac
cc=${CC:-cc}
cflags=$(pkg-config --cflags "$package")
libs=$(pkg-config --libs "$package")
# shellcheck disable=SC2086 # pkg-config output is a list of flags
"$cc" -std=c99 -Wall -Wextra -pedantic -Werror ${CFLAGS:-} $cflags -o "$out" "$here/$program.c" $libs $extra_libs
echo "built $out with: $cc $cflags $libs $extra_libs"
