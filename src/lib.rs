//! # mdl
//!
//! A modelling language and optimiser for the coupled design of an aircraft's
//! shape, its mission trajectory and its power and thermal management system,
//! with every derivative exact (forward-mode dual numbers from `num-dual`).
//!
//! The pipeline, one module per stage (imports flow one way):
//! `syntax` (pest → AST) → `semantic` (names, units, lowering) → `ir` (the
//! checked model) → `ad` (expression DAG, tape, sparse Jacobians and Hessians)
//! → `ocp` (collocation) → `solve` (SQP with clarabel QPs) → `sim`,
//! `results` (the solution file as data) → `report` (plots, markdown).
//! `driver` ties the stages together; `app` holds the commands that `api`
//! (the embedding interface) and `cli` (the `mdl` command) share.

pub mod ad;
pub mod aero;
pub mod api;
pub mod app;
pub mod cli;
pub mod diagnostics;
pub mod driver;
pub mod interp;
pub mod ir;
pub mod ocp;
pub mod ptms;
pub mod report;
pub mod results;
pub mod semantic;
pub mod sim;
pub mod solve;
pub mod syntax;
