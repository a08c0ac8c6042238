# Default command-line options for local runs (Snakemake reads this profile automatically).
cores: 2                   # this project's reference machine has 2 cores; override with -j
printshellcmds: true
scheduler: greedy          # Snakemake's default (ilp) runs an external solver (CBC) at every
                           # job selection, on the cores the jobs need, for a care (temp files
                           # freed soonest) this workflow does not need; greedy follows the
                           # rules' priorities (workflow/rules/common.smk) and fills the cores
rerun-incomplete: true     # after a crash, redo jobs whose outputs were left incomplete
keep-going: false
latency-wait: 5
show-failed-logs: true
force-use-threads: true     # run: jobs (the simulations) in threads of this process, not in new
                           # interpreters: the package is imported once (see rule simulate)
