//! `mdl graph`: the listing of every lowered PTMS graph, its drawings (DOT,
//! SVG) and, on request, the energy bookkeeping at random points.

use super::AppError;
use crate::ir::Model;
use crate::results::write_atomic;
use std::path::{Path, PathBuf};

/// What `mdl graph` produced for one graph.
pub struct GraphOutput {
    /// The vertices, edges, M̄ and D as text.
    pub listing: String,
    /// `GRAPH.dot` and `GRAPH.svg`.
    pub written: Vec<PathBuf>,
    /// The energy check: the number of points and the largest relative
    /// residual.
    pub energy: Option<(usize, f64)>,
    pub name: String,
}

/// Lists and draws every graph of `model` (read from `path`) into
/// `out_dir`, handing each graph's output to `show` as it is done; with
/// `energy`, checks the energy bookkeeping at 20 random points. Returns the
/// largest relative energy residual (0 without `energy`).
pub fn graphs(
    path: &Path,
    model: &Model,
    energy: bool,
    out_dir: &Path,
    show: &mut dyn FnMut(&GraphOutput),
) -> Result<f64, AppError> {
    if model.graphs.is_empty() {
        return Err(AppError::NoGraph {
            path: path.to_path_buf(),
        });
    }
    std::fs::create_dir_all(out_dir).map_err(|source| AppError::CreateDir {
        path: out_dir.to_path_buf(),
        source,
    })?;
    let mut worst = 0.0f64;
    for g in &model.graphs {
        let Some(ptms) = &g.ptms else { continue };
        let listing = crate::ptms::listing::listing(model, g, ptms);
        let mut written = vec![];
        for (ext, text) in [
            ("dot", crate::ptms::dot::to_dot(ptms, &g.name)),
            ("svg", crate::ptms::dot::to_svg(ptms, &g.name)),
        ] {
            let path = out_dir.join(format!("{}.{ext}", g.name));
            write_atomic(&path, text.as_bytes()).map_err(|source| AppError::WriteFile {
                path: path.clone(),
                source,
            })?;
            written.push(path);
        }
        let energy = if energy {
            let checks = crate::ptms::listing::energy_check(model, g.phase, ptms, 20, 1)?;
            let rel = checks.iter().map(|b| b.relative()).fold(0.0, f64::max);
            worst = worst.max(rel);
            Some((checks.len(), rel))
        } else {
            None
        };
        show(&GraphOutput {
            listing,
            written,
            energy,
            name: g.name.clone(),
        });
    }
    Ok(worst)
}
