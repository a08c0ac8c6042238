# The Fig. 3 thresholds as orbit bounds of model variants the paper's model leaves out: a drive
# harmonic, the viscoelastic eps(u), both (bouncing_bead.analysis.model_variants, issue 18);
# and the synthetic ramp of the experiment run on the best of them.


rule model_variants:
    input:
        sources("sim", "analysis", "plots", "paper.py"),
    output:
        table=MODEL_VARIANT_TABLE,
        figures=MODEL_VARIANT_FIGURES,
        ramp=MODEL_RAMP_TABLE,
    log:
        "results/logs/model_variants.log",
    priority: PRIORITY_LONG
    conda:
        CONDA_ENV
    resources:
        mem_mb=1000,
        runtime=30,
    params:
        model_variants=config["model_variants"],
        tolerance=config["claims"]["threshold_tolerance"],
        nu=config["experiment"]["nu"],
        g=config["experiment"]["g"],
        ramp=config["experiment"]["ramp"],
        release_noise=config["simulation"]["release_noise"],
        seed=config["experiment"]["seed"],
    script:
        "../scripts/model_variants.py"
