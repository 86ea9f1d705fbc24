#!/usr/bin/env bash
# The same bits whatever the CPU's libm and NumPy's SIMD dispatch: the pipeline on the small
# configuration (.test/config/config.yaml) three times, each in its own copy of the checkout
# with its own numba cache, and every numeric output compared byte for byte
# (.ci/compare_outputs.py; provenance, logs, html/png/pdf/svg excluded, see its docstring):
#   plain      as this machine runs it;
#   nofma      GLIBC_TUNABLES hides FMA/AVX2 from glibc, so libm takes its non-FMA
#              sin/cos/exp/atan2... (what an x86-64 without FMA gets);
#   nosimd     NPY_DISABLE_CPU_FEATURES names every NumPy dispatch target this CPU has, so
#              every ufunc takes its baseline loop.
# Each switch is first checked to take effect here (a libm / ufunc checksum must change);
# a switch that has nothing to switch on this CPU (no FMA, no dispatch target) is reported
# and its run still made.  Needs an x86-64 with FMA to test the libm path (CI has one).
#   --quick   the four paper runs and a multiverse shard in-process (.ci/bits_probe.py)
#             instead of the pipeline: the same three environments, a few minutes.
# Exit status 1 on any difference.  Wall times are printed per run.
set -euo pipefail
cd "$(dirname "$0")/.."
REPO=$PWD
MODE=full
[ "${1:-}" = "--quick" ] && MODE=quick
OUT=${DETERMINISM_OUT:-$(mktemp -d /tmp/afhsm-determinism.XXXXXX)}
mkdir -p "$OUT"
log() { printf '[determinism] %s\n' "$*"; }
PY=${PYTHON:-python}

NOFMA='glibc.cpu.hwcaps=-AVX2_Usable,-FMA_Usable,-AVX2,-FMA'
FEATURES=$("$PY" -c "from numpy._core._multiarray_umath import __cpu_dispatch__ as d, __cpu_features__ as f
print(' '.join(x for x in d if f.get(x)))")
log "NumPy dispatch targets on this CPU: '${FEATURES}'"

# --- do the switches take effect? (a quick look once saw no change: check, do not assume) ---
CHECK='
import hashlib, math, numpy as np
from numpy._core._multiarray_umath import __cpu_dispatch__ as d, __cpu_features__ as f
x = np.linspace(-40.0, 40.0, 200001)
libm = hashlib.sha256(np.array([math.exp(v / 4) + math.sin(v) + math.atan2(v, 3.0) for v in x]).tobytes()).hexdigest()[:16]
ufunc = hashlib.sha256((np.exp(x / 4) + np.sin(x) + np.power(1.3, x / 8) + np.logspace(-1.5, 0.5, 16)[5]).tobytes()).hexdigest()[:16]
print(libm, ufunc, ",".join(k for k in d if f.get(k)) or "-")'
read -r L0 U0 F0 <<<"$("$PY" -c "$CHECK")"
read -r L1 U1 F1 <<<"$(GLIBC_TUNABLES=$NOFMA "$PY" -c "$CHECK")"
read -r L2 U2 F2 <<<"$(NPY_DISABLE_CPU_FEATURES=$FEATURES "$PY" -c "$CHECK")"
if [ "$L1" != "$L0" ]; then log "nofma switch takes effect: libm checksum $L0 -> $L1"
else log "NOTE: the no-FMA tunable changes no libm result here (a CPU without FMA?): nofma run = plain run"; fi
if [ -n "$FEATURES" ] && [ "$F2" = "-" ] && [ "$U2" != "$U0" ]; then
    log "nosimd switch takes effect: dispatch targets '$F0' -> none, ufunc checksum $U0 -> $U2"
elif [ -n "$FEATURES" ]; then
    log "ERROR: NPY_DISABLE_CPU_FEATURES='$FEATURES' left targets '$F2', ufunc checksum $U0 -> $U2"; exit 2
else log "NOTE: no NumPy dispatch target above the baseline here: nosimd run = plain run"; fi

with_env() {  # with_env NAME CMD...: run CMD in the environment of run NAME
    local name=$1; shift
    case $name in
        plain) "$@" ;;
        nofma) GLIBC_TUNABLES=$NOFMA "$@" ;;
        nosimd) NPY_DISABLE_CPU_FEATURES=$FEATURES "$@" ;;
    esac
}

FAILED=0
T_ALL=$(date +%s)
if [ "$MODE" = quick ]; then
    for name in plain nofma nosimd; do
        T0=$(date +%s)
        NUMBA_CACHE_DIR="$OUT/numba-$name" PYTHONPATH="$REPO/src:$REPO" \
            with_env $name timeout 3600 "$PY" .ci/bits_probe.py "$OUT/$name.npz" 2>"$OUT/$name.log" \
            || { log "$name probe FAILED, see $OUT/$name.log"; tail -n 20 "$OUT/$name.log"; exit 2; }
        log "$name probe: $(( $(date +%s) - T0 )) s"
    done
    "$PY" .ci/compare_outputs.py --probes "$OUT/plain.npz" "$OUT/nofma.npz" "$OUT/nosimd.npz" || FAILED=1
else
    for name in plain nofma nosimd; do
        COPY=$OUT/$name
        rm -rf "$COPY" && mkdir -p "$COPY"
        # a copy of the working tree as it is (committed or not), without earlier outputs
        tar -C "$REPO" --exclude=./.git --exclude=./results --exclude=./.snakemake --exclude=./.venv \
            --exclude='*/__pycache__' -cf - . | tar -C "$COPY" -xf -
        T0=$(date +%s)
        (cd "$COPY" && NUMBA_CACHE_DIR="$OUT/numba-$name" PYTHONPATH="$COPY/src:$COPY" \
            with_env $name timeout 7200 snakemake --cores "${DETERMINISM_CORES:-2}" --configfile .test/config/config.yaml \
            >"$OUT/$name.log" 2>&1) || { log "$name pipeline FAILED, see $OUT/$name.log"; tail -n 30 "$OUT/$name.log"; exit 2; }
        log "$name pipeline: $(( $(date +%s) - T0 )) s"
    done
    "$PY" .ci/compare_outputs.py "$OUT/plain/results" "$OUT/nofma/results" "$OUT/nosimd/results" || FAILED=1
fi
log "total wall $(( $(date +%s) - T_ALL )) s (outputs in $OUT)"
exit $FAILED
