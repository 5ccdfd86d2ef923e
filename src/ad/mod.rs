//! Hash-consed expression DAG, tape, generic evaluation, sparsity, colouring,
//! Jacobians and Hessians.
//!
//! The design follows CasADi's SX virtual machine (Andersson, Gillis, Horn,
//! Rawlings, Diehl, "CasADi: a software framework for nonlinear optimization
//! and optimal control", Math. Prog. Comp. 11, 2019): scalar expressions form
//! a hash-consed DAG ([`Graph`]), which is sorted into a flat list of
//! instructions over a work array with reused slots ([`Tape`]). The tape is
//! evaluated by one loop generic over `num_dual::DualNum<f64>`: `f64` for
//! values, `DualSVec64<K>` for `K` directions, hyper-dual numbers for second
//! derivatives, one point or many points at once ([`Tape::eval_batch`]).
//! Two additions to the SX VM: `sin`/`cos` of one operand are one
//! instruction, and expensive work needed by one branch of a `select` only
//! is skipped per point where the branch is not taken ([`Guard`]).
//! The same instruction loop over bitsets gives the Jacobian and Hessian
//! patterns ([`Pattern`]); Jacobian columns are coloured greedily
//! (Gebremedhin, Manne, Pothen, "What color is your Jacobian?", SIAM Review
//! 47(4), 2005) so a Jacobian costs `⌈colours/K⌉` sweeps ([`JacobianPlan`]);
//! Hessians of weighted output sums are exact ([`HessianPlan`]).

pub mod color;
pub mod compiled;
mod eval;
pub mod graph;
pub mod hessian;
pub mod jacobian;
pub mod leaves;
pub mod ops;
pub mod sparsity;
pub mod tape;
mod workspace;

pub use color::{color_columns, Coloring};
pub use compiled::Compiled;
pub use graph::{Graph, ImportError, Node, NodeId};
pub use hessian::HessianPlan;
pub use jacobian::JacobianPlan;
pub use leaves::{compile_exprs, CompileError, LeafCompiled};
pub use ops::AdScalar;
pub use sparsity::Pattern;
pub use tape::{Guard, Instr, Tape, TapeError};
