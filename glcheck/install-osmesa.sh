#!/usr/bin/env bash
# Installs Mesa's off-screen OpenGL library (Debian/Ubuntu: libosmesa6) when it is missing,
# for glcheck and its test. Uses sudo only when not root. Exits non-zero if it cannot.
set -euo pipefail
if dpkg-query -W -f='${Status}' libosmesa6 2>/dev/null | grep -q 'ok installed'; then
    exit 0
fi
if ! command -v apt-get >/dev/null; then
    echo "install-osmesa.sh: no apt-get here: install Mesa's libOSMesa by hand" >&2
    exit 1
fi
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
"${sudo_cmd[@]}" apt-get update
"${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends libosmesa6
