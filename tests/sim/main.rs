//! Integrators (`mdl::sim`): Dormand–Prince 5(4) and Radau IIA(5) against closed forms,
//! their order of accuracy, stiff problems and errors.

mod rk45;
mod stiff;
