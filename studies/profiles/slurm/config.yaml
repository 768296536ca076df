# Snakemake profile for a SLURM cluster (generic cluster mode: works without SLURM accounting,
# which Snakemake 7's built-in --slurm executor requires). Used by `studies/run.sh TIER --slurm
# [PARTITION]`; the partition comes from the default resource slurm_partition.
cluster: "sbatch --parsable --partition={resources.slurm_partition} --cpus-per-task={threads} --job-name=parabench-{rule} --output=slurm-logs/%j.log"
cluster-status: "status.py"
cluster-cancel: "scancel"
jobs: 16
latency-wait: 60
max-status-checks-per-second: 2
local-cores: 1
