# winds stage targets (owned by the winds stage).
