# city stage targets (owned by the city stage).
