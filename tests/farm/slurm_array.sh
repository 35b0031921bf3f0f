#!/usr/bin/env bash
# The farm test (issue 14): a 12-frame shot rendered as a Slurm job array of 4 tasks on a
# single-node Slurm started here (munge + slurmctld + slurmd on localhost, a slurm.conf of
# its own under a temp dir), compared with one afterglow run of the same range: the files
# must be byte-identical (each task's warm-up reaches back to the range's first frame with
# this graph, so no tolerance is needed). Needs root (munged and slurmd run as root here,
# DESIGN.md) and Debian's slurm-wlm + munge (scripts/install-deps.sh).
#
#   tests/farm/slurm_array.sh build/bin/afterglow
set -euo pipefail
cli=$(realpath "$1")
for t in munged slurmctld slurmd sbatch squeue; do
    command -v "$t" >/dev/null || { echo "FAIL: $t not installed (scripts/install-deps.sh)"; exit 1; }
done
[ "$(id -u)" -eq 0 ] || { echo "FAIL: the single-node Slurm needs root"; exit 1; }

work=$(mktemp -d /tmp/afterglow-farm.XXXXXX)
chmod 755 "$work"
export SLURM_CONF=$work/slurm.conf
munge_dir=$work/munge
stop() {
    for pid in "$work/slurmd.pid" "$work/slurmctld.pid" "$munge_dir/munged.pid"; do
        [ -f "$pid" ] && kill "$(cat "$pid")" 2>/dev/null || true
    done
    sleep 1
    rm -rf "$work"
}
trap stop EXIT

# munge: a key of our own and a socket under the temp dir, not the system's.
mkdir -p "$munge_dir"
chown munge: "$munge_dir" 2>/dev/null || true
dd if=/dev/urandom bs=1 count=1024 of="$munge_dir/munge.key" status=none
chown munge: "$munge_dir/munge.key"
chmod 400 "$munge_dir/munge.key"
runuser -u munge -- munged --key-file="$munge_dir/munge.key" --socket="$munge_dir/socket" \
    --pid-file="$munge_dir/munged.pid" --log-file="$munge_dir/munged.log" \
    --seed-file="$munge_dir/seed" --force

host=$(hostname -s)
cpus=$(nproc)
mem=$(awk '/MemTotal/ {print int($2 / 1024 / 2)}' /proc/meminfo)
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("", 0)); print(s.getsockname()[1])'; }
mkdir -p "$work/state" "$work/spool"
cat > "$SLURM_CONF" <<CONF
ClusterName=afterglow-test
SlurmctldHost=$host
SlurmUser=root
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$munge_dir/socket
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld
slurmd
for i in $(seq 50); do
    sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)' && break
    sleep 0.2
done

# The shot: 12 frames of 48x48, the CLI's HDR test frame at exposures swinging over 3 EV
# (so the eye adaptation and the trail have history to carry), written by the CLI itself.
cd "$work"
mkdir -p shot
for k in $(seq 1 12); do
    ev=$(awk -v k="$k" 'BEGIN { printf "%.4f", 1.5 * sin(0.7 * k) }')
    cat > scale.json <<JSON
{"version": "1.0", "passes": [{"id": "e", "type": "exposure", "inputs": {"color": "scene.color"},
  "params": {"mode": "fixed", "compensation_ev": $ev}}], "outputs": {"o": "e.color"}}
JSON
    "$cli" run --graph scale.json --test-frame --size 48x48 --output "shot/beauty.$(printf %04d "$k").exr" --quiet >/dev/null
done
cat > graph.json <<'JSON'
{"version": "1.0", "passes": [
  {"id": "expose", "type": "exposure", "inputs": {"color": "scene.color"},
   "params": {"mode": "auto_average", "speed_up": 24, "speed_down": 24}},
  {"id": "trail", "type": "trail", "inputs": {"color": "expose.color"}, "params": {"alpha": 0.5}},
  {"id": "tm", "type": "tonemap", "inputs": {"color": "trail.color"}},
  {"id": "grain", "type": "film_grain", "inputs": {"color": "tm.color"},
   "params": {"intensity": 0.1, "seed": 3}},
  {"id": "out", "type": "gamma", "inputs": {"color": "grain.color"}}],
 "outputs": {"final": "out.color"}}
JSON

# One run, then the same job as a Slurm array (the sbatch script of docs/farm.md).
"$cli" run --graph graph.json --input 'shot/beauty.####.exr' --frames 1-12 \
    --output 'one/final.####.png' --quiet
cat > render.sbatch <<SBATCH
#!/bin/bash
#SBATCH --job-name=afterglow-shot
#SBATCH --array=0-3
#SBATCH --output=$work/logs/task-%a.log
#SBATCH --cpus-per-task=1
exec "$cli" run --graph $work/graph.json --input '$work/shot/beauty.####.exr' \
    --frames 1-12 --output '$work/farm/final.####.png'
SBATCH
mkdir -p logs
job=$(sbatch --parsable render.sbatch)
echo "submitted job $job"
for i in $(seq 600); do
    [ -z "$(squeue -h -j "$job" 2>/dev/null)" ] && break
    sleep 0.5
done
[ -z "$(squeue -h -j "$job" 2>/dev/null)" ] || { echo "FAIL: job $job still queued"; squeue; exit 1; }
cat logs/task-*.log
for t in 0 1 2 3; do
    grep -q "shard $t/4" "logs/task-$t.log" || { echo "FAIL: task $t did not render shard $t/4"; exit 1; }
done
status=0
for k in $(seq -f %04g 1 12); do
    if ! cmp -s "one/final.$k.png" "farm/final.$k.png"; then
        echo "FAIL: frame $k differs between the Slurm array and one run"
        status=1
    fi
done
[ $status -eq 0 ] && echo "PASS: 4 Slurm array tasks wrote the 12 frames of one run, byte for byte"
exit $status
