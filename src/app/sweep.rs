//! `mdl sweep`: the accuracy study of the multi-fidelity polar (paper §4.3),
//! an angle sweep of a wing of a static block with the VLM and with the
//! two-point fit.

use super::AppError;
use crate::aero::{Statics, Sweep, SweepSettings};
use crate::ir::Model;
use std::path::{Path, PathBuf};

/// What to sweep.
#[derive(Clone, Debug)]
pub struct SweepRequest {
    /// Take the design variables from this solution.json (otherwise the
    /// model's initial values, i.e. the baseline wing).
    pub solution: Option<PathBuf>,
    /// The wing (otherwise the first wing of the first static block).
    pub wing: Option<String>,
    /// First and last angle and step (deg).
    pub alpha_start: f64,
    pub alpha_end: f64,
    pub alpha_step: f64,
    /// The two fit angles (deg).
    pub alpha_fit: (f64, f64),
    /// Parasite drag added to both drags (otherwise the model's `CD_par`,
    /// else 0).
    pub cd_par: Option<f64>,
}

/// Sweeps a wing of `model` (read from `path`, which the messages name);
/// returns the wing's name and the sweep.
pub fn sweep(
    path: &Path,
    model: &Model,
    statics: &Statics,
    req: &SweepRequest,
) -> Result<(String, Sweep), AppError> {
    let m = model;
    let mut designs: Vec<f64> = m.designs.iter().map(|d| d.init).collect();
    if let Some(p) = &req.solution {
        let sol = crate::results::read_solution(p)?;
        for (d, v) in m.designs.iter().zip(designs.iter_mut()) {
            if let Some(x) = sol.design_value(&d.name) {
                *v = x;
            }
        }
    }
    let wing = &req.wing;
    let mut found = None;
    for ev in statics.blocks() {
        for (name, mesh) in ev
            .wing_meshes_at_designs(&designs)
            .map_err(|e| AppError::StaticBlock(e.to_string()))?
        {
            if found.is_none() && wing.as_ref().is_none_or(|w| *w == name) {
                found = Some((name, mesh));
            }
        }
    }
    let Some((name, mesh)) = found else {
        return Err(match wing {
            Some(w) => AppError::NoSuchWing {
                path: path.to_path_buf(),
                wing: w.clone(),
            },
            None => AppError::NoWing {
                path: path.to_path_buf(),
            },
        });
    };
    let cd_par = req
        .cd_par
        .or_else(|| {
            m.params
                .iter()
                .find(|p| p.name == "CD_par")
                .map(|p| p.value)
        })
        .unwrap_or(0.0);
    let settings = SweepSettings {
        alpha_start: req.alpha_start,
        alpha_end: req.alpha_end,
        alpha_step: req.alpha_step,
        alpha_fit: req.alpha_fit,
        cd_par,
    };
    let sw = crate::aero::sweep(mesh, &settings)?;
    Ok((name, sw))
}

/// Writes `sweep.csv` and `sweep.svg` into `out`; returns their paths.
pub fn write_sweep(sw: &Sweep, out: &Path) -> Result<(PathBuf, PathBuf), AppError> {
    let io = |source| AppError::WriteTo {
        dir: out.to_path_buf(),
        source,
    };
    std::fs::create_dir_all(out).map_err(io)?;
    let (csv, svg) = (out.join("sweep.csv"), out.join("sweep.svg"));
    sw.write_csv(&csv).map_err(io)?;
    sw.write_svg(&svg).map_err(io)?;
    Ok((csv, svg))
}
