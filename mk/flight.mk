# flight stage targets (owned by the flight stage).
