//! The SQP solver (`mdl::solve`) on problems with known solutions: Hock–Schittkowski
//! problems, both line searches, infeasible problems, warm starts, a hanging chain and a
//! brachistochrone NLP. Test problems are written once in [`support`], generic over the
//! number type.

mod support;

mod brachistochrone;
mod chain;
mod hs;
mod infeasible;
mod line_search;
mod warm;
