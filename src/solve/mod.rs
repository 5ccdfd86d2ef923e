//! The `Nlp` trait and the SQP optimiser (QP subproblems by clarabel).
//!
//! - [`Nlp`]: the problem interface (IPOPT `TNLP` style, fixed patterns);
//!   [`DenseNlp`] builds one from closures for small problems.
//! - [`Sqp`]: line-search SQP with a filter (Wächter & Biegler 2006) or an
//!   ℓ1 merit function, second-order correction, elastic mode, exact
//!   (regularised) or BFGS Hessians and IPOPT-style scaling and termination
//!   (Nocedal & Wright ch. 18).
//! - [`Solution`], [`Status`], [`Info`]: outcomes are statuses.
//!
//! This module knows nothing about the modelling language.

// Index loops over parallel arrays read like the formulas; `!(a >= b)` is
// deliberate in `validate()` so that NaN settings are rejected.
#![allow(
    clippy::needless_range_loop,
    clippy::nonminimal_bool,
    clippy::neg_cmp_op_on_partial_ord
)]

mod bfgs;
mod dense;
mod family;
mod filter;
mod ipm;
mod iterate;
mod kkt;
mod log;
mod multipliers;
mod nlp;
mod polish;
mod qp;
mod regularise;
mod scaled;
mod settings;
mod solution;
mod sqp;
mod vecops;

pub use dense::{DenseNlp, HessianFn, ScalarFn, VectorFn};
pub use log::{header as log_header, IterationInfo};
pub use nlp::Nlp;
pub(crate) use settings::settings_table;
pub use settings::{
    reference_markdown, BarrierUpdate, HessianMode, LineSearch, Method, PrintLevel, Range,
    RangeValue, SetError, SettingInfo, SettingType, SettingValue, SettingsError, SqpSettings,
};
pub use solution::{Info, Solution, Status};
pub use sqp::{set_single_threaded, Sqp, WarmStart};
