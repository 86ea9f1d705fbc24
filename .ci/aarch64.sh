#!/usr/bin/env bash
# The four paper runs and a small multiverse shard on aarch64 (emulated by Debian's
# qemu-user-static on an arm64 Debian bookworm root, Python 3.11 and the lock's wheels),
# compared bit for bit with the same computation on this x86-64 host (.ci/bits_probe.py).
# Built from Debian's and PyPI's packages only.  Without root or apt-get: "skipped", exit 0.
# The root and its wheels are cached under $AFHSM_AARCH64_CACHE (default
# /var/cache/afhsm-aarch64), so a rerun only runs the comparison.
# Exit status: 0 when every bit matches, 1 on any difference.
set -euo pipefail
export PATH="$PATH:/usr/local/sbin:/usr/sbin:/sbin"   # debootstrap lives in sbin
cd "$(dirname "$0")/.."
REPO=$PWD
log() { printf '[aarch64-ci] %s\n' "$*"; }
if [ "$(id -u)" != 0 ] || ! command -v apt-get >/dev/null; then
    echo "[aarch64-ci] skipped: needs root and apt-get to install qemu-user-static and debootstrap"
    exit 0
fi
CACHE=${AFHSM_AARCH64_CACHE:-/var/cache/afhsm-aarch64}
ROOT=$CACHE/root
SITE=$CACHE/site            # the aarch64 wheels, pip --target
OUT=${AARCH64_CI_OUT:-$(mktemp -d /tmp/afhsm-aarch64.XXXXXX)}
mkdir -p "$CACHE" "$OUT"
T0=$(date +%s)
# the Debian mirror apt already uses (CI's and this machine's sources), else deb.debian.org
MIRROR=$(grep -hoE '^(URIs:|deb) *https?://[^ ]+/debian/?( |$)' /etc/apt/sources.list.d/* /etc/apt/sources.list 2>/dev/null \
    | grep -oE 'https?://[^ ]+' | head -n 1 || true)
MIRROR=${MIRROR:-http://deb.debian.org/debian}

if ! command -v qemu-aarch64-static >/dev/null || ! command -v debootstrap >/dev/null; then
    log "installing qemu-user-static and debootstrap"
    timeout 300 apt-get update -qq >/dev/null
    DEBIAN_FRONTEND=noninteractive timeout 600 apt-get install -y -qq --no-install-recommends \
        qemu-user-static debootstrap >/dev/null
fi
QEMU=$(command -v qemu-aarch64-static)

# --- the arm64 root: debootstrap's first stage, then every cached .deb unpacked (no binfmt_misc
# in a container, so the second stage cannot run; dpkg-deb -x gives a working Python) ---
if [ ! -e "$ROOT/.afhsm-root-ok" ]; then
    log "debootstrap --foreign arm64 bookworm into $ROOT (mirror $MIRROR)"
    rm -rf "$ROOT"
    timeout 900 debootstrap --foreign --variant=minbase --arch=arm64 \
        --include=python3,python3-pip,libpython3.11 bookworm "$ROOT" "$MIRROR" >"$CACHE/debootstrap.log" 2>&1
    for deb in "$ROOT"/var/cache/apt/archives/*.deb; do dpkg-deb -x "$deb" "$ROOT"; done
    "$QEMU" -L "$ROOT" "$ROOT/usr/bin/python3.11" -c "import sys, platform; print(platform.machine(), sys.version)"
    touch "$ROOT/.afhsm-root-ok"
fi
ARMPY=("$QEMU" -L "$ROOT" "$ROOT/usr/bin/python3.11")

# --- the lock's versions as aarch64 wheels, under the emulator ---
PKGS=$(grep -oiE '^(numpy|scipy|numba|llvmlite|pyyaml|jsonschema|jsonschema-specifications|referencing|rpds-py|attrs|typing-extensions)==[^ ]+' \
    requirements/lock.txt | sort | tr '\n' ' ')
if [ ! -e "$SITE/.afhsm-site-ok" ] || [ "$(cat "$SITE/.afhsm-site-ok")" != "$PKGS" ]; then
    log "pip install (aarch64 wheels): $PKGS"
    rm -rf "$SITE"
    # shellcheck disable=SC2086
    timeout 1800 "${ARMPY[@]}" -m pip install --quiet --disable-pip-version-check --no-cache-dir \
        --target "$SITE" --only-binary=:all: $PKGS
    echo "$PKGS" >"$SITE/.afhsm-site-ok"
fi
T1=$(date +%s)
log "root and wheels ready: $(( T1 - T0 )) s"

# --- the probe: first on x86-64 (it draws the multiverse design: SALib needs pandas, not in the
# arm64 root), then in-process on aarch64 (an emulated Python cannot start arm64 subprocesses)
# on the same design points ---
export AFHSM_PROBE_POINTS=${AFHSM_PROBE_POINTS:-2}
log "probe on x86-64 (this host)"
NUMBA_CACHE_DIR=$OUT/numba-x86 PYTHONPATH="$REPO/src:$REPO" timeout 1800 python .ci/bits_probe.py "$OUT/x86_64.npz"
T2=$(date +%s)
log "x86-64 probe: $(( T2 - T1 )) s"
log "probe on aarch64 (emulated)"
AFHSM_PROBE_DESIGN_FROM=$OUT/x86_64.npz NUMBA_CACHE_DIR=$OUT/numba-arm PYTHONPATH="$SITE:$REPO/src:$REPO" \
    timeout 5400 "${ARMPY[@]}" .ci/bits_probe.py "$OUT/aarch64.npz" || log "aarch64 probe FAILED (what it saved is compared)"
T3=$(date +%s)
log "aarch64 probe: $(( T3 - T2 )) s; total $(( T3 - T0 )) s"
python .ci/compare_outputs.py --probes "$OUT/x86_64.npz" "$OUT/aarch64.npz"
