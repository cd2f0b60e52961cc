# eval stage targets (owned by the eval stage).
