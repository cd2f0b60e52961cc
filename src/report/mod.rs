//! Tables, statistics (t-tests) and the paper's report.
//!
//! [`stats`]: Student's t distribution (CDF via the regularised incomplete
//! beta function, quantile) and the unpaired Student/Welch t-tests.

mod error;
pub mod stats;

pub use error::ReportError;
pub use stats::{t_cdf, t_quantile, t_test, TTest, TTestKind};
