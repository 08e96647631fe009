#!/usr/bin/env bash
# Snakemake 7 --cluster-status for SLURM: prints running, success or failed for the job id given (the output of
# `sbatch --parsable`, which may be "ID;CLUSTER"). Asks slurmctld first (scontrol knows a job until MinJobAge after
# its end), then the accounting database (sacct) when the cluster has one. A controller that does not answer means
# "running": Snakemake asks again, it must not retry a job that may be fine.
set -u
id=${1%%;*}
state=""
if out=$(scontrol show job -o "$id" 2>&1); then
  state=$(sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' <<<"$out" | head -n 1)
elif ! grep -qi 'invalid job id' <<<"$out"; then
  echo running
  exit 0
fi
if [ -z "$state" ] && command -v sacct >/dev/null; then
  state=$(sacct -j "$id" -X -n -P -o State 2>/dev/null | head -n 1 | awk '{print $1}')
fi
case "$state" in
  COMPLETED) echo success ;;
  PENDING | CONFIGURING | RUNNING | COMPLETING | SUSPENDED | REQUEUED | REQUEUE_FED | REQUEUE_HOLD | RESIZING | \
    SIGNALING | STAGE_OUT | RESV_DEL_HOLD | SPECIAL_EXIT) echo running ;;
  "") echo failed ;;  # neither the controller nor the accounting knows it
  *) echo failed ;;   # FAILED, CANCELLED, TIMEOUT, OUT_OF_MEMORY, NODE_FAIL, PREEMPTED, BOOT_FAIL, DEADLINE
esac
