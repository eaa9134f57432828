#!/bin/sh
# npm_install.sh PREFIX: Foxglove's client library and its WebSocket into PREFIX/node_modules
# (the build tree), for the end-to-end tests. Exits 0 without them when Node, npm or the
# registry cannot be had: the tests then skip, saying why.
set -u
prefix=$1
if [ -f "$prefix/node_modules/@foxglove/ws-protocol/package.json" ] && [ -f "$prefix/node_modules/ws/package.json" ]; then
  echo "npm packages present in $prefix/node_modules"; exit 0
fi
command -v node >/dev/null || { echo "SKIP: no node (Debian package nodejs): the bridge's end-to-end tests skip"; exit 0; }
command -v npm >/dev/null || { echo "SKIP: no npm (Debian package npm): the bridge's end-to-end tests skip"; exit 0; }
if npm install --prefix "$prefix" --no-audit --no-fund --no-save @foxglove/ws-protocol@0.8.0 ws@8 >"$prefix/npm_install.log" 2>&1; then
  echo "installed @foxglove/ws-protocol and ws into $prefix/node_modules"
else
  echo "SKIP: npm install failed (the bridge's end-to-end tests skip):"; cat "$prefix/npm_install.log"
fi
exit 0
