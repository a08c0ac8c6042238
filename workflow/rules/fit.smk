# Fits of Eq. (3) (a, b, Gamma_s), Eq. (7) (nu_c*) and Eq. (8) (a*), with bootstrap intervals,
# the paper-vs-reproduction verdicts and the sensitivity to the open choices.


rule fit:
    input:
        FIT_SOURCES,
        runs="results/tables/simulations.parquet",
    output:
        constants=report(
            "results/tables/constants.csv",
            caption="../report/constants.rst",
            category="Constants",
        ),
        lines="results/tables/lines.csv",
        per_eps="results/tables/nu_c_star.csv",
        points="results/tables/points.csv",
        sensitivity=report(
            "results/tables/sensitivity.csv",
            caption="../report/sensitivity.rst",
            category="Constants",
        ),
    params:
        fit=config["fit"],
        sensitivity=config.get("sensitivity", []),
        seed=config.get("seed", 0),
    log:
        "results/logs/fit.log",
    benchmark:
        "results/benchmarks/fit.tsv"
    script:
        "../scripts/fit.py"


rule constants:
    input:
        "results/tables/constants.csv",
        "results/tables/sensitivity.csv",
