#!/usr/bin/env bash
# Installs the system packages lightcuts needs on Debian 12 / 13 or Ubuntu: Intel Embree (the
# ray tracer) and libclang (bindgen reads Embree's header with it). Does nothing when they
# are already there; uses sudo only when not root.
set -euo pipefail

packages=(libembree-dev libclang-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
echo "setup: installing ${missing[*]}" >&2
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
