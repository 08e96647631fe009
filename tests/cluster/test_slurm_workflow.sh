#!/usr/bin/env bash
# ctest slurm_workflow: workflow/Snakefile run through sbatch on a real one-node SLURM cluster started here.
#
#   test_slurm_workflow.sh --gcmap BUILD/gcmap [--subjects 8] [--vertices 3000] [--budget 220] [--keep DIR]
#                          [--restart-times 1]   (0: no retry, so the test must fail: a check of the check)
#
# 1. a generated study (gcmap synth --cohort), registered in one process (gcmap cohort register -j 2);
# 2. munged, slurmctld and slurmd on the loopback (tests/cluster/local_slurm.sh: own key, ports, state in a temp
#    folder, proctrack/linuxproc, task/none, no cgroups, 2 CPUs);
# 3. snakemake --profile workflow/profiles/slurm (sbatch per subject, status.sh, scancel), with one subject's job
#    made to fail the first time (tests/cluster/fail_once_gcmap.sh): the failure is reported, the job retried;
# 4. the store equals the in-process one array by array (compare_stores.py); every job ran under SLURM;
# 5. the cluster is stopped and nothing of it is left running (also when the test fails: trap EXIT, and a detached
#    reaper when the test itself is killed, e.g. by ctest's TIMEOUT).
# Needs root (slurmd runs the jobs as root here) and Debian's slurm-wlm, munge, snakemake, python3-h5py: skips
# (exit 77) without them, fails instead when GCMAP_REQUIRE_CLUSTER=1 (.ci/run sets it).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
gcmap="" subjects=8 vertices=3000 budget=220 keep="" restarts=1
while [ $# -gt 0 ]; do
  case "$1" in
    --gcmap) gcmap=$(realpath "$2"); shift 2 ;;
    --subjects) subjects=$2; shift 2 ;;
    --vertices) vertices=$2; shift 2 ;;
    --budget) budget=$2; shift 2 ;;
    --keep) keep=$2; shift 2 ;;
    --restart-times) restarts=$2; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
[ -x "$gcmap" ] || { echo "FAIL: --gcmap EXECUTABLE is required" >&2; exit 1; }

skip() {
  if [ "${GCMAP_REQUIRE_CLUSTER:-0}" = 1 ]; then
    echo "FAIL: $* (and GCMAP_REQUIRE_CLUSTER=1)"
    exit 1
  fi
  echo "skipping: $*"
  exit 77
}
[ "$(id -u)" -eq 0 ] || skip "not root (slurmd must run the jobs as their user; run as root, as CI does)"
for p in munged munge unmunge slurmctld slurmd sbatch squeue scontrol scancel sinfo snakemake setsid timeout pgrep find; do
  command -v "$p" >/dev/null || skip "$p not found (scripts/install-deps.sh installs slurm-wlm, munge, procps and snakemake)"
done
/usr/bin/python3 -c 'import h5py, numpy' 2>/dev/null || skip "/usr/bin/python3 has no h5py"

source "$here/local_slurm.sh"
T=$(mktemp -d /tmp/gcmap-slurm-test-XXXXXX)
chmod 755 "$T"
deadline=$((SECONDS + budget))
left() {
  local r=$((deadline - SECONDS))
  [ $r -gt 5 ] || r=5
  echo $r
}

status=1
cleanup() {
  local rc=$?
  set +e
  trap - EXIT TERM INT HUP
  if [ $status -ne 0 ] && [ $rc -eq 0 ]; then rc=1; fi
  if [ $rc -ne 0 ]; then
    echo "--- the test failed (exit $rc); the end of the logs:"
    for f in "$T"/run/snakemake.log "$T"/cluster/log/slurmctld.log "$T"/cluster/log/slurmd.log; do
      [ -f "$f" ] && { echo "--- $f"; tail -n 40 "$f"; }
    done
  fi
  slurm_stop
  local rest
  rest=$(slurm_leftovers)
  if [ -n "$rest" ]; then
    echo "FAIL: still running after the cluster was stopped:"
    echo "$rest"
    rc=1
  fi
  if [ -n "$keep" ]; then
    rm -rf "$keep" && cp -a "$T" "$keep" && echo "kept the run in $keep"
  fi
  rm -rf "$T"
  exit $rc
}
trap cleanup EXIT
trap 'echo "interrupted"; exit 143' TERM INT HUP

fail() {
  echo "FAIL: $*"
  exit 1
}
t0=$SECONDS

# 1. The study and the in-process store.
timeout "$(left)" "$gcmap" synth -o "$T/study" --vertices "$vertices" --cohort "$subjects" --effect-scale 2 >/dev/null
timeout "$(left)" "$gcmap" cohort register "$T/study" -o "$T/inproc" -j 2 --no-gifti --json >"$T/inproc.json" ||
  fail "gcmap cohort register: $(cat "$T/inproc.json")"
echo "in-process store: $((SECONDS - t0)) s for $subjects subjects of $vertices vertices"

# 2. The cluster.
t1=$SECONDS
slurm_start "$T/cluster" "$T"
echo "cluster up in $((SECONDS - t1)) s"

# 3. The workflow through sbatch; sub-002's first job fails.
mkdir -p "$T/run"
export GCMAP_REAL=$gcmap GCMAP_FAIL_ONCE_SUBJECT=sub-002 GCMAP_FAIL_ONCE_MARK=$T/attempts-sub-002
t2=$SECONDS
set +e
(cd "$T/run" &&
  CI=true timeout -k 10 "$(left)" snakemake -s "$repo/workflow/Snakefile" --profile "$repo/workflow/profiles/slurm" \
    --jobs "$subjects" --restart-times "$restarts" --latency-wait 10 --config study="$T/study" out="$T/smk" \
    gcmap="$here/fail_once_gcmap.sh" extra="--no-gifti" >"$T/run/snakemake.log" 2>&1)
smk=$?
set -e
# (CI=true: Snakemake 7 waits 1 s instead of 10 s between rounds of status checks.)
echo "snakemake through sbatch: exit $smk in $((SECONDS - t2)) s"
[ $smk -eq 0 ] || fail "snakemake exited $smk"

# The failure was reported and retried: two attempts, the first one's SLURM job FAILED and named in the report.
[ "$(wc -l <"$GCMAP_FAIL_ONCE_MARK")" -eq 2 ] || fail "sub-002 ran $(wc -l <"$GCMAP_FAIL_ONCE_MARK") times (expected 2)"
failed_job=$(sed -n 's/^attempt by SLURM job \([0-9]*\)$/\1/p' "$GCMAP_FAIL_ONCE_MARK" | head -n 1)
[ -n "$failed_job" ] || fail "the failing attempt did not run as a SLURM job: $(cat "$GCMAP_FAIL_ONCE_MARK")"
grep -q "Error in rule register_one" "$T/run/snakemake.log" || fail "snakemake did not report the failed job"
grep -A12 "Error in rule register_one" "$T/run/snakemake.log" | grep -q "sub-002" ||
  fail "the failure report does not name sub-002"
grep -q "external: $failed_job" "$T/run/snakemake.log" || grep -q "cluster_jobid: $failed_job" "$T/run/snakemake.log" ||
  fail "the failure report does not name SLURM job $failed_job"
grep -q "injected failure" "$T/run/slurm-logs/register_one-$failed_job.out" ||
  fail "the failing job's SLURM log has no error line"
[ "$("$repo/workflow/profiles/slurm/status.sh" "$failed_job")" = failed ] || fail "status.sh $failed_job is not 'failed'"
echo "sub-002: SLURM job $failed_job failed, reported by snakemake, retried as job" \
  "$(sed -n '2s/^attempt by SLURM job //p' "$GCMAP_FAIL_ONCE_MARK")"

# Every job ran under SLURM: subjects + 1 retry + gather, all COMPLETED but the one FAILED.
states=$(scontrol show job -o | sed -n 's/.*JobName=\([^ ]*\) .*JobState=\([A-Z_]*\).*/\1 \2/p' | sort | uniq -c)
echo "SLURM jobs (count, name, state):"
echo "$states"
n_ok=$(grep -c "register_one-.*\.out$" <(ls "$T/run/slurm-logs") || true)
[ "$n_ok" -eq $((subjects + 1)) ] || fail "$n_ok register_one SLURM logs (expected $((subjects + 1)))"
grep -q " $subjects gcmap-register_one COMPLETED" <<<"$states" || fail "not $subjects completed register_one jobs"
grep -q " 1 gcmap-register_one FAILED" <<<"$states" || fail "not 1 failed register_one job"
grep -q " 1 gcmap-gather COMPLETED" <<<"$states" || fail "no completed gather job"

# 4. The same store as the in-process run.
/usr/bin/python3 "$here/compare_stores.py" "$T/inproc/cohort.h5" "$T/smk/cohort.h5" || fail "the stores differ"

# 5. Stop the cluster: nothing left.
slurm_stop
rest=$(slurm_leftovers)
[ -z "$rest" ] || fail "still running after the cluster was stopped: $rest"
pgrep -f -- "$T/cluster/slurm.conf" >/dev/null && fail "a daemon of this cluster is still running"
echo "cluster stopped, nothing left running (pgrep -f $T/cluster/slurm.conf: none)"
status=0
echo "slurm_workflow passed in $((SECONDS - t0)) s"
