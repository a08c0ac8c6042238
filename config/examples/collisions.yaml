# A study of your own: two restitution coefficients at five Gamma, without and with bead-bead
# collisions (nu_c = 0, 0.1, 1 and 10 per plate period), the fits of Eqs. (3), (7), (8) and
# Figs. 1, 4 and 5 (about a minute on 2 cores). Run it in a directory of its own, apart from
# the shipped results/:
#
#   uv run snakemake -j2 fig1 fig4 fig5 constants --configfile config/examples/collisions.yaml --directory studies/collisions
#
# (outputs in studies/collisions/results/). It sets only what the study needs: a config given
# with --configfile replaces config/config.yaml, and every key left out takes the default of
# workflow/schemas/*.schema.yaml (config/README.md lists them: the fit choices are those of
# the full reproduction). Eq. (3) is fitted across eps, so the free sweep needs at least two
# eps; Eq. (7) per eps, across nu_c, so the collision sweep needs at least three nu_c (with
# fewer, nu_c* and a* are `undetermined` in constants.csv).

simulation:
  target_rel_se: null       # runs of a fixed n_periods (the default goes on to a 0.5 % error)

sweeps:
  free:                     # nu_c = 0: Fig. 1 and the fit of Eq. (3)
    eps: [0.80, 0.90]
    nu_c: [0.0]
    gamma: {start: 1.5, stop: 2.5, step: 0.25}
    n_periods: 20000
    n_seeds: 4
  collisions:               # Figs. 4-5 and the fits of Eqs. (7)-(8); its nu_c = 0 runs are the free sweep's
    eps: [0.80, 0.90]
    nu_c: [0.0, 0.1, 1.0, 10.0]
    gamma: {start: 1.5, stop: 2.5, step: 0.25}
    n_periods: 20000
    n_seeds: 4

figures:                    # the eps and nu_c drawn: values of sweeps.collisions
  fig4_eps: 0.90
  fig5_eps: [0.80, 0.90]
  fig5_nu_c: [0.0, 10.0]
