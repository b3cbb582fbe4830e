#!/usr/bin/env bash
# Fetches the real input data of the gallery and opal-bake (tools/data/README.md) from the npm
# registry and converts it to plain files:
#   <out>/bunny.obj            the Stanford bunny (npm `bunny`, positions + cells -> OBJ)
#   <out>/hdri/<name>.exr      18 Poly Haven HDR maps (npm `@pmndrs/assets`, base64 EXR modules)
#   <out>/models/<name>.glb    3 Draco-compressed glTF models of @pmndrs/assets (bunny, suzi, pmndrs)
#   <out>/LICENSES.md          where each file came from and under which licence
# Usage: tools/data/fetch.sh [OUT]   (OUT defaults to build/data, which git ignores)
# Idempotent: does nothing when OUT/.stamp records the same package versions. Needs node and
# npm; `npm pack` checks each tarball against the registry's integrity hash, and this script
# also checks it against the hash pinned below.
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
OUT="${1:-$ROOT/build/data}"

BUNNY="bunny@1.0.1"
BUNNY_SHA256="381e02c74b98cf18814d7bec794726ef70b9c67e037273e82054d0043f6ae303"
ASSETS="@pmndrs/assets@1.7.0"
ASSETS_SHA256="152bd218a3390703f184f0c6ce16e73c8f0a87f32d38530d418a09d33d8208dc"
STAMP="$BUNNY $ASSETS converter-1"

if [ -f "$OUT/.stamp" ] && [ "$(cat "$OUT/.stamp")" = "$STAMP" ]; then
    echo "[data] up to date in $OUT"
    exit 0
fi
for tool in node npm tar sha256sum; do
    command -v "$tool" >/dev/null || { echo "[data] $tool is required" >&2; exit 1; }
done

TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
echo "[data] fetching $BUNNY and $ASSETS from the npm registry"
(cd "$TMP" && npm pack --silent "$BUNNY" "$ASSETS" >/dev/null)
check() {
    local file="$1" expected="$2" actual
    actual="$(sha256sum "$TMP/$file" | cut -d' ' -f1)"
    [ "$actual" = "$expected" ] || { echo "[data] $file: sha256 $actual, expected $expected" >&2; exit 1; }
}
check bunny-1.0.1.tgz "$BUNNY_SHA256"
check pmndrs-assets-1.7.0.tgz "$ASSETS_SHA256"
mkdir -p "$TMP/bunny" "$TMP/assets"
tar -xzf "$TMP/bunny-1.0.1.tgz" -C "$TMP/bunny"
tar -xzf "$TMP/pmndrs-assets-1.7.0.tgz" -C "$TMP/assets"

# Convert into a fresh folder, then replace OUT's files (a failed run leaves OUT as it was).
STAGE="$TMP/out"
node "$HERE/convert.mjs" "$TMP/bunny/package" "$TMP/assets/package" "$STAGE"
cp "$HERE/README.md" "$STAGE/LICENSES.md"
mkdir -p "$OUT"
rm -rf "$OUT/hdri" "$OUT/models"
cp -r "$STAGE/." "$OUT/"
echo "$STAMP" >"$OUT/.stamp"
echo "[data] wrote $(find "$OUT" -type f ! -name .stamp | wc -l) files to $OUT"
