#!/usr/bin/env bash
# Bring the API documentation pages' code into the package (served at /docs and /redoc from
# src/bimnav/app/server/static/vendor/, never from a CDN: sites are often offline) from the npm registry:
#   bash scripts/vendor_docs.sh
set -euo pipefail
cd "$(dirname "$0")/.."
swagger="swagger-ui-dist@5.36.0"
redoc="redoc@2.5.4"
vendor="src/bimnav/app/server/static/vendor"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
(cd "$work" && npm pack --silent "$swagger" "$redoc" >/dev/null && mkdir s r \
    && tar xzf swagger-ui-dist-*.tgz -C s && tar xzf redoc-*.tgz -C r)
rm -rf "$vendor/swagger-ui" "$vendor/redoc"  # three.js beside them is scripts/vendor_three.sh's
mkdir -p "$vendor/swagger-ui" "$vendor/redoc"
cp "$work"/s/package/{swagger-ui-bundle.js,swagger-ui.css,LICENSE,NOTICE} "$vendor/swagger-ui/"
cp "$work"/r/package/bundles/redoc.standalone.js "$work"/r/package/LICENSE "$vendor/redoc/"
# the bundles name their source maps, which are left out
sed -i '/^\/\/# sourceMappingURL=/d' "$vendor/swagger-ui/swagger-ui-bundle.js" "$vendor/redoc/redoc.standalone.js"
sed -i 's#/\*\# sourceMappingURL=[^*]*\*/##' "$vendor/swagger-ui/swagger-ui.css"
printf '%s\n' "$swagger" "$redoc" >"$vendor/VERSIONS"
