# Fits of Eq. (3) (a, b, Gamma_s; free sweep alone, so that Fig. 1 needs no nu_c run), then
# of Eq. (7) (nu_c*) and Eq. (8) (a*), with bootstrap intervals, the paper-vs-reproduction
# verdicts and the sensitivity to the open choices.


rule fit_free:
    input:
        FIT_SOURCES,
        runs="results/tables/runs_free.parquet",
    output:
        constants="results/tables/constants_free.csv",
        lines="results/tables/lines_free.csv",
        points="results/tables/points_free.csv",
    log:
        "results/logs/fit_free.log",
    priority: PRIORITY_CHAIN
    conda:
        CONDA_ENV
    params:
        fit=config["fit"],
        sensitivity=config.get("sensitivity", []),
        seed=config.get("seed", 0),
    script:
        "../scripts/fit_free.py"


rule fit:
    input:
        FIT_SOURCES,
        runs="results/tables/simulations.parquet",
    output:
        constants="results/tables/constants.csv",
        lines="results/tables/lines.csv",
        per_eps="results/tables/nu_c_star.csv",
        points="results/tables/points.csv",
        sensitivity="results/tables/sensitivity.csv",
    log:
        "results/logs/fit.log",
    conda:
        CONDA_ENV
    params:
        fit=config["fit"],
        sensitivity=config.get("sensitivity", []),
        seed=config.get("seed", 0),
    script:
        "../scripts/fit.py"


rule constants:
    input:
        "results/tables/constants.csv",
        "results/tables/sensitivity.csv",
