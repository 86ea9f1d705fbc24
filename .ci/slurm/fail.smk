# A workflow whose only job fails: under SLURM the run must fail, not hang.
rule all:
    input:
        "failed.txt",


rule fail:
    output:
        "failed.txt",
    resources:
        mem_mb=100,
        runtime=2,
    shell:
        "echo 'deliberate failure' >&2; exit 3"
