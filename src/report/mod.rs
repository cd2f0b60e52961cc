//! Tables, statistics (t-tests) and the paper's report.
