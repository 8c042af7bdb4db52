#!/usr/bin/env bash
# Make .venv with bimnav installed, from nothing, on Debian 12 / Python 3.11: exactly the versions of a
# lock in requirements/ (hashes checked), bimnav itself editable, nothing else.
# Usage: scripts/setup.sh          bimnav alone (requirements/runtime.txt)
#        scripts/setup.sh test     with the test extra (requirements/test.txt), Debian's chromium, Node.js with
#                                  the npm tools of package-lock.json (the glTF validator), libsdformat-dev
set -euo pipefail
cd "$(dirname "$0")/.."
extras="${1:-}"
case "$extras" in
    "" | test) ;;
    *) echo "usage: scripts/setup.sh [test]" >&2; exit 2 ;;
esac

if ! python3 -c 'import sys; assert sys.version_info >= (3, 11)' 2>/dev/null; then
    echo "bimnav needs Python 3.11 or newer as python3" >&2
    exit 1
fi
if [ ! -x .venv/bin/python ]; then
    if ! python3 -m venv .venv 2>/dev/null; then
        # Debian ships venv separately.
        rm -rf .venv
        if [ "$(id -u)" = 0 ]; then
            apt-get update -qq && apt-get install -y -qq python3-venv >/dev/null
        else
            echo "python3 -m venv failed: install Debian's python3-venv (sudo apt-get install python3-venv)" >&2
            exit 1
        fi
        python3 -m venv .venv
    fi
fi
if [ "$extras" = "test" ] && [ ! -x /usr/bin/chromium ]; then
    # The browser tests drive Debian's Chromium (Playwright must not download a browser).
    if [ "$(id -u)" = 0 ]; then
        apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
    else
        echo "the browser tests need Debian's chromium: sudo apt-get install chromium" >&2
        exit 1
    fi
fi
if [ "$extras" = "test" ]; then
    # The glTF tests run the Khronos validator (npm gltf-validator, locked in package-lock.json) on Debian's
    # Node.js; the Gazebo tests compile a checker against Debian's SDFormat
    need=()
    command -v npm >/dev/null || need+=(nodejs npm)
    pkg-config --exists sdformat12 2>/dev/null || need+=(libsdformat-dev pkg-config)
    command -v g++ >/dev/null || need+=(g++)
    if [ "${#need[@]}" -gt 0 ]; then
        if [ "$(id -u)" = 0 ]; then
            apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}" >/dev/null
        else
            echo "the 3-D export tests need Debian's ${need[*]}: sudo apt-get install ${need[*]}" >&2
            exit 1
        fi
    fi
    npm_sum="$(sha256sum package-lock.json | cut -d" " -f1)"
    if [ "$(cat node_modules/.bimnav-lock 2>/dev/null || true)" != "$npm_sum" ]; then
        npm ci --no-audit --no-fund --loglevel=error >/dev/null
        echo "$npm_sum" >node_modules/.bimnav-lock
    fi
fi
# the lock installed last, with the sum of it and pyproject.toml: a test environment holds everything bimnav
# alone needs, so the demo's set-up keeps it
stamp=".venv/.bimnav-lock"
lock_sum() { cat "requirements/$1.txt" pyproject.toml | sha256sum | cut -d" " -f1; }
lock="${extras:-runtime}"
have="$(cat "$stamp" 2>/dev/null || true)"
if [ "$have" != "$lock $(lock_sum "$lock")" ] && { [ "$lock" = test ] || [ "$have" != "test $(lock_sum test)" ]; }; then
    rm -f "$stamp"
    .venv/bin/python -m pip install -q --require-hashes -r "requirements/$lock.txt"
    .venv/bin/python -m pip install -q --no-deps --no-build-isolation -e .
    broken="$(.venv/bin/python -m pip check)" || { echo "$broken" >&2; exit 1; }
    echo "$lock $(lock_sum "$lock")" >"$stamp"
fi
# whatever was installed by hand since goes (the lock the environment holds says what stays)
.venv/bin/python scripts/lock.py prune "requirements/$(cut -d" " -f1 "$stamp").txt"
