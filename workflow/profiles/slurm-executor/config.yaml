# Snakemake 8 profile for a SLURM cluster, with the executor plugin (snakemake-executor-plugin-slurm, from PyPI or
# conda: Debian bookworm has neither Snakemake 8 nor the plugin, so this profile is not exercised by the tests here;
# the Snakemake 7 profile in ../slurm is, by ctest slurm_workflow):
#   snakemake -s workflow/Snakefile --profile workflow/profiles/slurm-executor --config study=STUDY out=OUT gcmap=...
# The plugin submits with sbatch and follows the jobs with sacct itself (it needs SLURM accounting), so there is no
# status script; partition and account are resources. Edit slurm_partition / slurm_account for your site.
executor: slurm
jobs: 500
retries: 2
keep-going: true
rerun-incomplete: true
latency-wait: 60
printshellcmds: true
default-resources:
  slurm_partition: "compute"
  slurm_account: "mylab"
  mem_mb: 2000
  runtime: 30
  cpus_per_task: 1
set-resources:
  gather:
    mem_mb: 8000
    runtime: 60
