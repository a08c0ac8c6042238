"""From the runs table to the paper's constants: the equations and fits (``fit``: Eqs. 3, 7,
8, bootstrap, verdicts) and the tables the fit rules write (``constants``)."""
