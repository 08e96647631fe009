# Snakemake 7 profile for a SLURM cluster (Debian bookworm's snakemake 7.21; see docs/cohort.md):
#   snakemake -s workflow/Snakefile --profile workflow/profiles/slurm --config study=STUDY out=OUT gcmap=$PWD/build/gcmap
# Every subject is one sbatch job (1 CPU, the rule's mem_mb, its runtime in minutes); a job's state comes from
# status.sh (scontrol, then sacct), so a job that SLURM kills (time limit, memory, node failure) is seen as failed
# and retried, with more memory at each attempt (the Snakefile's mem_mb grows with the attempt).
# Site settings (partition, account, QOS) go into the sbatch line, e.g. "--partition=short --account=lab".
cluster: >-
  mkdir -p slurm-logs &&
  sbatch --parsable --job-name=gcmap-{rule} --cpus-per-task={threads} --mem={resources.mem_mb}
  --time={resources.runtime} --output=slurm-logs/{rule}-%j.out
cluster-status: status.sh
cluster-cancel: scancel
jobs: 500
restart-times: 2
keep-going: true
rerun-incomplete: true
latency-wait: 60
max-jobs-per-second: 20
max-status-checks-per-second: 5
printshellcmds: true
