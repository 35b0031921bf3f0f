#!/usr/bin/env bash
# The farm test (issues 14, 24): a 12-frame shot rendered as a Slurm job array of 4 tasks on
# a single-node Slurm started here (munge + slurmctld + slurmd on localhost, a slurm.conf of
# its own under a temp dir, one GPU slot), compared with one afterglow run of the same range:
# the files must be byte-identical (each task's warm-up reaches back to the range's first
# frame with this graph, so no tolerance is needed). The job is docs/farm.md's own sbatch
# script, copied out of the doc with only its array size, frame range and CPU count made
# smaller, run with `bash` from a folder holding just the graph and the shot, as a user
# would: it must create its log folder itself and take its GPU by AFTERGLOW_DEVICE=slurm.
# Needs root (munged and slurmd run as root here, DESIGN.md) and Debian's slurm-wlm +
# munge (scripts/install-deps.sh).
#
#   tests/farm/slurm_array.sh build/bin/afterglow
set -euo pipefail
cli=$(realpath "$1")
doc=$(dirname "$(realpath "$0")")/../../docs/farm.md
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
mkdir -p "$work/state" "$work/spool" "$work/dev"
# One GPU slot whose device node is a copy of /dev/null's (Slurm wants a character device):
# Slurm binds it (CUDA_VISIBLE_DEVICES=0 for the task holding it) without a GPU, and its
# ordinal 0 is then this machine's lavapipe.
mknod "$work/dev/gpu0" c 1 3
echo "Name=gpu File=$work/dev/gpu0" > "$work/gres.conf"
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
GresTypes=gpu
NodeName=$host CPUs=$cpus RealMemory=$mem Gres=gpu:1 State=UNKNOWN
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
mkdir -p job/shot010
for k in $(seq 1001 1012); do
    ev=$(awk -v k="$k" 'BEGIN { printf "%.4f", 1.5 * sin(0.7 * k) }')
    cat > scale.json <<JSON
{"version": "1.0", "passes": [{"id": "e", "type": "exposure", "inputs": {"color": "scene.color"},
  "params": {"mode": "fixed", "compensation_ev": $ev}}], "outputs": {"o": "e.color"}}
JSON
    "$cli" run --graph scale.json --test-frame --size 48x48 --output "job/shot010/beauty.$k.exr" --quiet >/dev/null
done
cat > job/grade.json <<'JSON'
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

# One run, then the same job as docs/farm.md's Slurm script, submitted as the doc says.
"$cli" run --graph job/grade.json --input 'job/shot010/beauty.####.exr' --frames 1001-1012 \
    --output 'one/final.####.png' --quiet
# `afterglow` on the PATH is the CLI under test, behind a line that logs how the task was bound.
mkdir -p bin
cat > bin/afterglow <<SH
#!/bin/sh
echo "task \${SLURM_ARRAY_TASK_ID:-?}: AFTERGLOW_DEVICE=\${AFTERGLOW_DEVICE:-} CUDA_VISIBLE_DEVICES=\${CUDA_VISIBLE_DEVICES:-unset}"
exec "$cli" "\$@"
SH
chmod +x bin/afterglow
export PATH=$work/bin:$PATH
awk '/^## Slurm/ {slurm = 1} slurm && /^```sh$/ {on = 1; next} on && /^```$/ {exit} on' "$doc" \
    > job/render.sbatch
# Smaller than the doc's shot: each edit must find its text, or the doc changed under the test.
edit() {
    grep -qF -- "$1" job/render.sbatch || { echo "FAIL: docs/farm.md's script lacks '$1'"; exit 1; }
    sed -i "s|$1|$2|" job/render.sbatch
}
edit '--array=0-9' '--array=0-3'
edit '--frames 1001-1240' '--frames 1001-1012'
edit '--cpus-per-task=4' '--cpus-per-task=1'
grep -q 'AFTERGLOW_DEVICE=slurm' job/render.sbatch || { echo "FAIL: the script does not pick its GPU"; exit 1; }
[ ! -e job/logs ] || { echo "FAIL: the job folder is not clean"; exit 1; }
out=$(cd job && bash render.sbatch)
echo "$out"
job=$(echo "$out" | awk '/Submitted batch job/ {print $4}')
[ -n "$job" ] || { echo "FAIL: the script did not submit a job"; exit 1; }
for i in $(seq 600); do
    [ -z "$(squeue -h -j "$job" 2>/dev/null)" ] && break
    sleep 0.5
done
[ -z "$(squeue -h -j "$job" 2>/dev/null)" ] || { echo "FAIL: job $job still queued"; squeue; exit 1; }
ls job/logs/shot010-*.log >/dev/null 2>&1 ||
    { echo "FAIL: no task wrote its log (job/logs/ missing: Slurm creates no folder)"; exit 1; }
cat job/logs/shot010-*.log
for t in 0 1 2 3; do
    log=job/logs/shot010-$t.log
    grep -q "shard $t/4" "$log" || {
        echo "FAIL: task $t did not render shard $t/4"
        tail -n 30 "$work/slurmd.log" "$work/slurmctld.log"
        exit 1
    }
    grep -q "AFTERGLOW_DEVICE=slurm CUDA_VISIBLE_DEVICES=0" "$log" ||
        { echo "FAIL: task $t was not bound to the GPU slot"; exit 1; }
done
status=0
for k in $(seq 1001 1012); do
    if ! cmp -s "one/final.$k.png" "job/out/shot010/final.$k.png"; then
        echo "FAIL: frame $k differs between the Slurm array and one run"
        status=1
    fi
done
[ $status -eq 0 ] && echo "PASS: docs/farm.md's script, as 4 Slurm array tasks bound to a GPU slot, wrote the 12 frames of one run, byte for byte"
exit $status
