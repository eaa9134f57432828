#!/bin/sh
# npm_install.sh PREFIX: Foxglove's MCAP reader and what it needs into PREFIX/node_modules (in
# the build tree, apart from the bridge's: npm prunes what it did not install), for mcap_record_test. Exits 0 without them when Node, npm or the registry cannot
# be had: the test then skips, saying why.
set -u
prefix=$1
mkdir -p "$prefix"
packages="@mcap/core@2 @mcap/nodejs@1 @foxglove/wasm-zstd@1 @foxglove/wasm-lz4@1 ajv@8"
have=1
for p in @mcap/core @mcap/nodejs @foxglove/wasm-zstd @foxglove/wasm-lz4 ajv; do
  [ -f "$prefix/node_modules/$p/package.json" ] || have=0
done
[ "$have" -eq 1 ] && { echo "npm packages present in $prefix/node_modules"; exit 0; }
command -v node >/dev/null || { echo "SKIP: no node (Debian package nodejs): the MCAP read-back test skips"; exit 0; }
command -v npm >/dev/null || { echo "SKIP: no npm (Debian package npm): the MCAP read-back test skips"; exit 0; }
# shellcheck disable=SC2086
if npm install --prefix "$prefix" --no-audit --no-fund --no-save $packages >"$prefix/npm_install_mcap.log" 2>&1; then
  echo "installed $packages into $prefix/node_modules"
else
  echo "SKIP: npm install failed (the MCAP read-back test skips):"; cat "$prefix/npm_install_mcap.log"
fi
exit 0
