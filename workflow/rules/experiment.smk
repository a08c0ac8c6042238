# Synthetic experiment branch (placeholder until issue 4 lands).
EXPERIMENT_OUTPUTS = []
