#!/usr/bin/env bash
# Move the locks in requirements/ forward: resolve pyproject.toml's ranges afresh (uv pip compile, hashes),
# install the result and run the whole suite on it. The new locks are kept only if everything passes;
# otherwise the old ones are put back and reinstalled. Prints which versions moved either way.
#   bash scripts/update_lock.sh
set -euo pipefail
cd "$(dirname "$0")/.."
uv_version="0.13.15"
tools=".venv-lock"  # uv lives apart: .venv holds exactly the lock
if [ ! -x "$tools/bin/uv" ] || [ "$("$tools/bin/uv" --version | cut -d" " -f2)" != "$uv_version" ]; then
    rm -rf "$tools"
    python3 -m venv "$tools"
    "$tools/bin/python" -m pip install -q "uv==$uv_version"
fi
old="$(mktemp -d -t bimnav-lock-old-XXXXXX)"
new="$(mktemp -d -t bimnav-lock-new-XXXXXX)"
trap 'rm -rf "$old" "$new"' EXIT
cp requirements/runtime.txt requirements/test.txt "$old/"
python3 scripts/lock.py compile "$new" "$tools/bin/uv"
echo "moved in the test lock (the runtime lock pins a subset, at the same versions):"
python3 scripts/lock.py moved "$old/test.txt" "$new/test.txt"
if cmp -s "$old/test.txt" "$new/test.txt" && cmp -s "$old/runtime.txt" "$new/runtime.txt"; then
    echo "the locks are current"
    exit 0
fi
cp "$new/runtime.txt" "$new/test.txt" requirements/
if bash scripts/test.sh; then
    echo "the suite passed: the new locks are kept in requirements/ (commit them)"
else
    cp "$old/runtime.txt" "$old/test.txt" requirements/
    bash scripts/setup.sh test
    echo "the suite failed on the new locks: the old ones are back in requirements/ and installed" >&2
    exit 1
fi
