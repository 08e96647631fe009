#!/usr/bin/env bash
# gcmap, except that the first `cohort register-one ... --subject $GCMAP_FAIL_ONCE_SUBJECT` fails (exit 1, one line
# on stderr), as a job on a broken node would. Every call for that subject appends a line to $GCMAP_FAIL_ONCE_MARK,
# so the test can count the attempts. The real executable is $GCMAP_REAL. Used by test_slurm_workflow.sh only.
set -euo pipefail
subject=""
prev=""
for a in "$@"; do
  [ "$prev" = "--subject" ] && subject=$a
  prev=$a
done
if [ -n "$subject" ] && [ "$subject" = "${GCMAP_FAIL_ONCE_SUBJECT:-}" ]; then
  echo "attempt by SLURM job ${SLURM_JOB_ID:-none}" >>"$GCMAP_FAIL_ONCE_MARK"
  if [ "$(wc -l <"$GCMAP_FAIL_ONCE_MARK")" -eq 1 ]; then
    echo "gcmap: error: $subject: injected failure (first attempt, SLURM job ${SLURM_JOB_ID:-none})" >&2
    exit 1
  fi
fi
exec "$GCMAP_REAL" "$@"
