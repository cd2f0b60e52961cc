# train stage targets (owned by the train stage).
