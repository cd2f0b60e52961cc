//! Tables, statistics (t-tests) and the paper's report.
//!
//! [`stats`]: Student's t distribution (CDF via the regularised incomplete
//! beta function, quantile) and the unpaired Student/Welch t-tests.
//! [`eval_table`]: rows of `teevtol eval` next to Dijkstra and the Pareto
//! front (CSV, Markdown with the policy × field matrix, JSON). [`paper`]:
//! Table I, Table II, the four t-tests and the Pareto summary. [`population`]:
//! per policy × field class success (Wilson interval), gaps and crashes.

mod error;
pub mod eval_table;
pub mod paper;
pub mod population;
pub mod stats;

pub use error::ReportError;
pub use eval_table::{Crash, EvalRow, EvalRun, Reference, EVAL_SCHEMA};
pub use stats::{t_cdf, t_quantile, t_test, TTest, TTestKind};
