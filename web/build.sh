#!/bin/sh
# Rebuild the playground's editor bundle (src/moviola/serve/static/editor.js) from the
# locked npm packages. Only needed after changing web/editor.js or the packages.
set -e
cd "$(dirname "$0")"
npm ci --no-audit --no-fund
npm run build
