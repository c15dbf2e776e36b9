#!/usr/bin/env bash
# Installs qemu's user-mode emulator (Debian package qemu-user, which provides
# qemu-x86_64) if it is missing, for tests/platform_matrix.rs. Needs root to
# install; does nothing when qemu-x86_64 is already on PATH.
#
#   tests/platform/install-qemu.sh
#
# Exit status: 0 qemu-x86_64 is available, 1 it is not (reason on stderr).
set -euo pipefail
fail() { echo "qemu: $*" >&2; exit 1; }

command -v qemu-x86_64 >/dev/null && exit 0
[ "$(id -u)" = 0 ] || fail "qemu-x86_64 is not installed and installing it needs root: apt-get install qemu-user"
echo "qemu: installing qemu-user" >&2
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq >&2 || fail "apt-get update failed"
apt-get install -y -qq --no-install-recommends qemu-user >&2 || fail "apt-get install qemu-user failed"
command -v qemu-x86_64 >/dev/null || fail "qemu-user is installed but qemu-x86_64 is not on PATH"
