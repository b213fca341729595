#!/usr/bin/env bash
# Workers for a crosscut sweep as a Slurm job array: each array task is one worker
# process on its own node, dialling the server, leaving when the queue stays empty.
#
#   crosscut-server --listen 0.0.0.0:50051 --db sweeps.db \
#       --token-file ~/.crosscut/token --tls-cert server.pem --tls-key server.key &
#   crosscut submit sweep.yaml --server head:50051 --token-file ~/.crosscut/token --tls-ca ca.pem
#   CROSSCUT_SERVER=head:50051 sbatch --array=1-16 deploy/slurm-workers.sh
#
#SBATCH --job-name=crosscut-worker
#SBATCH --nodes=1
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=8
#SBATCH --time=24:00:00
#SBATCH --signal=TERM@120
#SBATCH --output=crosscut-worker-%A_%a.log
set -euo pipefail
: "${CROSSCUT_SERVER:?set CROSSCUT_SERVER=host:port of crosscut-server}"
token_file=${CROSSCUT_TOKEN_FILE:-$HOME/.crosscut/token}
ca=${CROSSCUT_TLS_CA:-$HOME/.crosscut/ca.pem}
cpus=${SLURM_CPUS_PER_TASK:-1}
# Smoke and standard runs scale better as several jobs per node than as threads per job;
# CROSSCUT_THREADS_PER_JOB trades one for the other.
threads=${CROSSCUT_THREADS_PER_JOB:-2}
jobs=$(( cpus / threads > 0 ? cpus / threads : 1 ))
# Slurm sends SIGTERM 120 s before the time limit: the worker returns its leases.
exec crosscut-worker --server "$CROSSCUT_SERVER" --token-file "$token_file" --tls-ca "$ca" \
  --jobs "$jobs" --threads "$threads" --name "slurm-${SLURM_ARRAY_JOB_ID:-0}-${SLURM_ARRAY_TASK_ID:-0}" \
  --exit-when-idle "${CROSSCUT_IDLE_EXIT_S:-300}"
