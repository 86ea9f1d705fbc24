#!/usr/bin/env bash
# A real single-node SLURM on localhost (Debian's slurmctld, slurmd, munge; no systemd),
# then the robustness sweep through Snakemake's SLURM executor compared with the local
# executor, and a deliberately failing job that must fail the run.  Every call runs
# under `timeout`; every daemon started here is stopped by its PID on exit.
# Needs root and Debian's packages (as on CI).  Writes its timings to $OUT/slurm.json.
set -euo pipefail
export PATH="$PATH:/usr/local/sbin:/usr/sbin:/sbin"   # daemons and runuser live in sbin
cd "$(dirname "$0")/.."
REPO=$PWD
OUT=${SLURM_CI_OUT:-$(mktemp -d /tmp/afhsm-slurm.XXXXXX)}
mkdir -p "$OUT"
log() { printf '[slurm-ci] %s\n' "$*"; }

# The machine is left as it was found.  A SLURM client configured for a controller that is no longer
# running costs every later `snakemake` start on this machine 9 s of waiting: Snakemake imports every
# installed executor plugin, and the SLURM plugin's import runs `scontrol show config` (timeout 10 s),
# which retries the dead controller (measured: `snakemake -n` on the .test config 16 s wall for 7 s CPU,
# 9 s wall with the client removed; without slurm.conf, scontrol looks for a configless controller for
# 59 s instead).  So the SLURM and munge packages of PACKAGES that were not installed before are purged
# on exit (other libraries apt pulled in stay: they run nothing), and slurm.conf is put back or removed.
PACKAGES=(slurmctld slurmd slurm-client munge slurm-wlm-basic-plugins libmunge2)
ADDED=()
for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed" || ADDED+=("$p")
done
CONF_BACKUP=
if [ -e /etc/slurm/slurm.conf ]; then CONF_BACKUP=$(mktemp); cp -p /etc/slurm/slurm.conf "$CONF_BACKUP"; fi

stop_daemons() {
    for f in /run/slurmd.pid /run/slurmctld.pid /run/munge/munged.pid; do
        if [ -s "$f" ]; then kill "$(cat "$f")" 2>/dev/null || true; fi
    done
    sleep 1
    for f in /run/slurmd.pid /run/slurmctld.pid /run/munge/munged.pid; do
        if [ -s "$f" ]; then kill -9 "$(cat "$f")" 2>/dev/null || true; rm -f "$f"; fi
    done
}
cleanup() {
    set +e
    stop_daemons
    if [ -n "$CONF_BACKUP" ]; then cp -p "$CONF_BACKUP" /etc/slurm/slurm.conf; rm -f "$CONF_BACKUP"
    else rm -f /etc/slurm/slurm.conf; fi
    if [ "${#ADDED[@]}" -gt 0 ]; then
        log "removing what this script installed: ${ADDED[*]}"
        DEBIAN_FRONTEND=noninteractive timeout 300 apt-get purge -y -qq "${ADDED[@]}" >/dev/null 2>&1 \
            || log "could not remove ${ADDED[*]}: every later snakemake start here waits for scontrol"
    fi
}
trap cleanup EXIT

log "installing slurm + munge"
timeout 300 apt-get update -qq >/dev/null
DEBIAN_FRONTEND=noninteractive timeout 300 apt-get install -y -qq --no-install-recommends \
    slurmctld slurmd slurm-client munge >/dev/null

# A daemon or saved job state left by an earlier, interrupted run (a killed CI job on a
# machine whose disk persisted) would hold the node 'allocated': stop it and start clean.
stop_daemons
rm -rf /var/lib/slurm/slurmctld /var/lib/slurm/slurmd

HOST=$(hostname -s)
mkdir -p /run/munge /var/lib/slurm/slurmctld /var/lib/slurm/slurmd /var/log/slurm /etc/slurm
chown munge:munge /run/munge
chown -R slurm:slurm /var/lib/slurm /var/log/slurm
[ -s /etc/munge/munge.key ] || timeout 30 /usr/sbin/mungekey --create >/dev/null 2>&1 || true
timeout 30 runuser -u munge -- /usr/sbin/munged
MEM=$(awk '/MemAvailable/ {print int($2 / 1024 / 2)}' /proc/meminfo)
cat > /etc/slurm/slurm.conf <<CONF
ClusterName=afhsm-ci
SlurmctldHost=${HOST}(127.0.0.1)
SlurmUser=slurm
AuthType=auth/munge
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=/var/log/slurm/jobcomp.log
ReturnToService=2
MinJobAge=300
StateSaveLocation=/var/lib/slurm/slurmctld
SlurmdSpoolDir=/var/lib/slurm/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
NodeName=${HOST} NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=${MEM} State=UNKNOWN
PartitionName=ci Nodes=${HOST} Default=YES MaxTime=INFINITE State=UP
CONF
log "starting slurmctld and slurmd"
timeout 30 /usr/sbin/slurmctld -c   # -c: no job state recovered from any earlier run
timeout 30 /usr/sbin/slurmd
for _ in $(seq 1 60); do
    state=$(timeout 5 sinfo -h -o %T 2>/dev/null | head -n1 || true)
    [ "$state" = "idle" ] && break
    sleep 0.5
done
[ "$state" = "idle" ] || { log "node never became idle (state '$state')"; tail -n 20 /var/log/slurm/*.log; exit 1; }
timeout 60 srun -N1 -n1 hostname >/dev/null
log "node idle, srun works"

SLURM_FLAGS=(--profile "$REPO/profiles/slurm" --jobs 4 --latency-wait 5 --retries 0
             --default-resources slurm_partition=ci mem_mb=500 runtime=10
             --slurm-status-command squeue --slurm-init-seconds-before-status-checks 1)
TARGET=results/robustness/hold_fractions.csv
sweep() {  # sweep DIR [extra snakemake args...]
    local dir=$1; shift
    mkdir -p "$dir"
    timeout 900 python -m snakemake -s "$REPO/Snakefile" "$TARGET" --directory "$dir" \
        --configfile "$REPO/.ci/slurm/tiny.yaml" "$@"
}

log "sweep with the local executor"
t0=$(date +%s.%N)
sweep "$OUT/local" --cores 2 > "$OUT/local.log" 2>&1 || { tail -n 40 "$OUT/local.log"; exit 1; }
t1=$(date +%s.%N)
log "the same sweep through the SLURM executor"
sweep "$OUT/slurm" "${SLURM_FLAGS[@]}" > "$OUT/slurm.log" 2>&1 || { tail -n 60 "$OUT/slurm.log"; exit 1; }
t2=$(date +%s.%N)
njobs=$(grep -c "^rule \|^localrule " "$OUT/local.log" || true)

log "comparing outputs (byte for byte)"
for f in $TARGET $(cd "$OUT/local" && ls results/robustness/mc/*.csv); do
    cmp "$OUT/local/$f" "$OUT/slurm/$f" || { log "DIFFERS: $f"; exit 1; }
done
grep -q "slurm" "$OUT/slurm.log" || { log "the SLURM run did not use the SLURM executor"; exit 1; }

log "a tiny Sobol multiverse, local and through SLURM (sharded; results must not depend on the executor)"
MV_TARGET=results/multiverse/joint.json
for ex in local slurm; do
    if [ "$ex" = local ]; then flags=(--cores 2); else flags=("${SLURM_FLAGS[@]}"); fi
    mkdir -p "$OUT/mv_$ex"
    timeout 900 python -m snakemake -s "$REPO/Snakefile" "$MV_TARGET" results/multiverse/sensitivity.csv \
        --directory "$OUT/mv_$ex" --configfile "$REPO/.ci/slurm/tiny_sobol.yaml" "${flags[@]}" \
        > "$OUT/mv_$ex.log" 2>&1 || { tail -n 60 "$OUT/mv_$ex.log"; exit 1; }
done
for f in $MV_TARGET results/multiverse/runs.csv results/multiverse/sensitivity.csv results/multiverse/flip_points.csv; do
    cmp "$OUT/mv_local/$f" "$OUT/mv_slurm/$f" || { log "DIFFERS: $f"; exit 1; }
done

log "a deliberately failing job must fail the run (not hang)"
mkdir -p "$OUT/fail"
set +e
timeout 300 python -m snakemake -s "$REPO/.ci/slurm/fail.smk" --directory "$OUT/fail" "${SLURM_FLAGS[@]}" \
    > "$OUT/fail.log" 2>&1
rc=$?
set -e
if [ "$rc" -eq 124 ]; then log "the failing run hung until the timeout"; exit 1; fi
if [ "$rc" -eq 0 ]; then log "the failing run reported success"; exit 1; fi
grep -q "FAILED\|Error in rule fail" "$OUT/fail.log" || { log "no failure reported"; tail -n 30 "$OUT/fail.log"; exit 1; }

python - "$OUT" "$t0" "$t1" "$t2" "$njobs" <<'PY'
import json, sys
out, t0, t1, t2, n = sys.argv[1], *map(float, sys.argv[2:5]), int(sys.argv[5])
res = {"local_s": round(t1 - t0, 1), "slurm_s": round(t2 - t1, 1), "jobs": n,
       "overhead_per_job_s": round((t2 - t1 - (t1 - t0)) / max(n, 1), 1)}
json.dump(res, open(f"{out}/slurm.json", "w"), indent=1)
print("[slurm-ci] timings:", res)
PY
log "OK: SLURM sweep and Sobol multiverse equal the local ones; a failing job fails the run"
