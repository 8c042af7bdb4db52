#!/usr/bin/env bash
# Bring three.js (MIT) into the package for the GUI's 3-D view (served from
# src/bimnav/app/server/static/vendor/three/, never from a CDN: sites are often offline), from the npm
# registry:
#   bash scripts/vendor_three.sh
# Its ES module build (three.module.min.js and the three.core.min.js it imports) and the addons the view
# uses (GLTFLoader with the two utilities it imports, OrbitControls), in one folder: the addons' bare
# import of 'three' is pointed at the build beside them (a page under a content security policy that
# forbids inline scripts has no import map).
set -euo pipefail
cd "$(dirname "$0")/.."
three="three@0.185.0"
vendor="src/bimnav/app/server/static/vendor/three"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
(cd "$work" && npm pack --silent "$three" >/dev/null && tar xzf three-*.tgz)
rm -rf "$vendor"
mkdir -p "$vendor"
cp "$work"/package/build/{three.module.min.js,three.core.min.js} "$work"/package/LICENSE "$vendor/"
for addon in loaders/GLTFLoader.js controls/OrbitControls.js utils/BufferGeometryUtils.js utils/SkeletonUtils.js; do
  sed -e "s#from 'three';#from './three.module.min.js';#" -e "s#from '\.\./utils/#from './#" \
      "$work/package/examples/jsm/$addon" >"$vendor/$(basename "$addon")"
done
echo "$three" >"$vendor/VERSION"
