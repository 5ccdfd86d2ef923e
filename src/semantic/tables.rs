//! Table declarations: units, interpolation method, loading the points
//! (CSV files relative to the declaring file, or inline `data(xs, ys)`),
//! conversion to SI, and validation by `crate::interp`.
//!
//! The points are converted to SI at load time. Every method offered
//! (linear, Akima, PCHIP, natural cubic, bilinear, tensor natural cubic) is
//! equivariant under affine maps of each axis and of the values, so the
//! SI-scaled table is the same interpolant as the table in the written units.

use super::codes;
use super::scope::{Checker, Ctx, Scope, TableInfo};
use super::units::Unit;
use crate::diagnostics::{Diagnostic, Span};
use crate::interp::{Extrapolation, Method1, Method2, Table1D, Table2D, TableError};
use crate::ir;
use crate::syntax::ast;
use std::sync::Arc;

const METHODS_1D: &[&str] = &["linear", "akima", "pchip", "cubic"];
const METHODS_2D: &[&str] = &["bilinear", "bicubic"];

/// A table declaration with its interpolation method and extrapolation,
/// as the builders need them.
struct TableSpec<'t> {
    t: &'t ast::TableDecl,
    m: &'t str,
    extrap: Extrapolation,
}

impl<'a> Checker<'a> {
    /// Resolves a table's argument and value units (at declaration).
    pub fn declare_table(&mut self, t: &ast::TableDecl) -> TableInfo {
        let mut args = vec![];
        for a in &t.args {
            args.push(
                self.unit_of(a.unit.as_ref())
                    .ok()
                    .flatten()
                    .unwrap_or(Unit::ONE),
            );
        }
        let out = self
            .unit_of(t.unit.as_ref())
            .ok()
            .flatten()
            .unwrap_or(Unit::ONE);
        TableInfo {
            args,
            out,
            ir: None,
        }
    }

    /// Loads table `k` (declared by `t` in a file whose directory is `dir`).
    pub fn load_table(
        &mut self,
        k: usize,
        t: &ast::TableDecl,
        scope: &Scope,
        dir: &std::path::Path,
    ) {
        let n = t.args.len();
        if n == 0 || n > 2 {
            self.emit(
                Diagnostic::error(
                    codes::ARITY,
                    format!(
                        "a table takes 1 or 2 arguments, `{}` declares {n}",
                        t.name.name
                    ),
                )
                .with_primary(t.name.span, "here"),
            );
            return;
        }
        let extrap = if t.extrapolate {
            Extrapolation::Extrapolate
        } else {
            Extrapolation::Clamp
        };
        let m = t.method.name.as_str();
        if !self.check_table_method(t, n) {
            return;
        }
        let spec = TableSpec { t, m, extrap };
        let info_args = self.tables[k].args.clone();
        let out = self.tables[k].out;
        let (src, want) = match &t.source.kind {
            ast::TableSourceKind::Csv { .. } => ("csv", 1),
            ast::TableSourceKind::Csv2d { .. } => ("csv2d", 2),
            ast::TableSourceKind::History { .. } => ("history", 1),
            ast::TableSourceKind::Data { .. } => ("data", 1),
        };
        if n != want {
            self.source_arity(t.source.span, src, want, n);
            return;
        }
        let table = match &t.source.kind {
            ast::TableSourceKind::Csv { path, xcol, ycol } => {
                let xu = self.column_unit(xcol, info_args[0]);
                let yu = self.column_unit(ycol, out);
                let text = self
                    .read_data(dir, path)
                    .filter(|_| xu.is_some() && yu.is_some());
                text.and_then(|text| {
                    match crate::interp::csv::read_columns(&text, &xcol.name, &ycol.name) {
                        Ok(xy) => self.build1(&spec, xy, (xu?, yu?), Some(path)),
                        Err(e) => {
                            self.table_error(t, &e, Some(path));
                            None
                        }
                    }
                })
            }
            ast::TableSourceKind::Csv2d { path } => {
                let text = self.read_data(dir, path);
                text.and_then(|text| self.grid_table(&spec, &text, (&info_args, out), path))
            }
            ast::TableSourceKind::History { results, series } => {
                self.history_table(t, results, series, method1(m), extrap)
            }
            ast::TableSourceKind::Data { xs, ys } => {
                let mut ctx = Ctx::in_scope(scope);
                // Inline points are in the declared units (or carry their own).
                let xv = self.eval_const(&mut ctx, xs, Some(info_args[0]), None, "table points");
                let yv = self.eval_const(&mut ctx, ys, Some(out), None, "table values");
                let (Some(xv), Some(yv)) = (xv, yv) else {
                    return;
                };
                let x: Vec<f64> = xv
                    .ids()
                    .iter()
                    .filter_map(|&i| self.b.as_const(i))
                    .collect();
                let y: Vec<f64> = yv
                    .ids()
                    .iter()
                    .filter_map(|&i| self.b.as_const(i))
                    .collect();
                // Already SI: build directly.
                self.build1(&spec, (x, y), (Unit::ONE, Unit::ONE), None)
            }
        };
        if let Some(tb) = table {
            self.model.tables.push(tb);
            self.tables[k].ir = Some(self.model.tables.len() - 1);
        }
    }

    /// The interpolation method of a table with `n` arguments is one of
    /// the `n`-D methods (reported otherwise).
    fn check_table_method(&mut self, t: &ast::TableDecl, n: usize) -> bool {
        let m = t.method.name.as_str();
        let (list, other) = if n == 1 {
            (METHODS_1D, METHODS_2D)
        } else {
            (METHODS_2D, METHODS_1D)
        };
        if list.contains(&m) {
            return true;
        }
        let msg = if other.contains(&m) {
            format!(
                "`{m}` is a {}-D method, but table `{}` has {n} argument{}",
                if n == 1 { 2 } else { 1 },
                t.name.name,
                if n == 1 { "" } else { "s" }
            )
        } else {
            format!("unknown interpolation method `{m}`")
        };
        let mut d = Diagnostic::error(codes::TABLE_METHOD, msg)
            .with_primary(t.method.span, "not available here")
            .with_note(format!("{n}-D methods: {}", list.join(", ")));
        if let Some(s) = super::suggest::did_you_mean(m, list.iter().copied()) {
            d = d.with_hint(format!("did you mean `{s}`?"));
        }
        self.emit(d);
        false
    }

    /// A 2-D table from the grid of a `csv2d` file, converted to SI by the
    /// argument units `args` and the value unit `out`.
    fn grid_table(
        &mut self,
        spec: &TableSpec<'_>,
        text: &str,
        (args, out): (&[Unit], Unit),
        path: &ast::StrLit,
    ) -> Option<ir::Table> {
        let t = spec.t;
        let (gx, gy, gz) = match crate::interp::csv::read_grid(text) {
            Ok(g) => g,
            Err(e) => {
                self.table_error(t, &e, Some(path));
                return None;
            }
        };
        let x: Vec<f64> = gx.iter().map(|&v| args[0].to_si(v)).collect();
        let y: Vec<f64> = gy.iter().map(|&v| args[1].to_si(v)).collect();
        let z: Vec<f64> = gz.iter().map(|&v| out.to_si(v)).collect();
        let method = if spec.m == "bilinear" {
            Method2::Bilinear
        } else {
            Method2::Bicubic
        };
        match Table2D::new(x, y, z, method, spec.extrap) {
            Ok(tb) => Some(ir::Table::Two(Arc::new(tb))),
            Err(e) => {
                self.table_error(t, &e, Some(path));
                None
            }
        }
    }

    /// A 1-D table from points `(x, y)` in the units `(xu, yu)`.
    fn build1(
        &mut self,
        spec: &TableSpec<'_>,
        (x, y): (Vec<f64>, Vec<f64>),
        (xu, yu): (Unit, Unit),
        path: Option<&ast::StrLit>,
    ) -> Option<ir::Table> {
        let x = x.iter().map(|&v| xu.to_si(v)).collect();
        let y = y.iter().map(|&v| yu.to_si(v)).collect();
        match Table1D::new(x, y, method1(spec.m), spec.extrap) {
            Ok(tb) => Some(ir::Table::One(Arc::new(tb))),
            Err(e) => {
                self.table_error(spec.t, &e, path);
                None
            }
        }
    }

    fn source_arity(&mut self, span: Span, src: &str, want: usize, n: usize) {
        self.emit(
            Diagnostic::error(
                codes::ARITY,
                format!(
                    "`{src}(...)` gives a {want}-D table, but the table declares {n} argument{}",
                    if n == 1 { "" } else { "s" }
                ),
            )
            .with_primary(span, "this source")
            .with_hint(if want == 1 {
                "use `csv2d(path)` for a grid"
            } else {
                "use `csv(path, xcol, ycol)` or `data(xs, ys)`"
            }),
        );
    }

    /// Reads a data file relative to `dir`; a missing file is E301 on the path.
    pub(super) fn read_data(
        &mut self,
        dir: &std::path::Path,
        path: &ast::StrLit,
    ) -> Option<String> {
        let full = dir.join(&path.value);
        match std::fs::read_to_string(&full) {
            Ok(s) => Some(s),
            Err(e) => {
                self.emit(
                    Diagnostic::error(
                        codes::DATA_FILE,
                        format!("cannot read data file `{}`: {e}", full.display()),
                    )
                    .with_primary(path.span, "this file")
                    .with_note(
                        "data paths are relative to the directory of the file that names them",
                    ),
                );
                None
            }
        }
    }

    fn table_error(&mut self, t: &ast::TableDecl, e: &TableError, path: Option<&ast::StrLit>) {
        let code = if matches!(e, TableError::NotIncreasing { .. }) {
            codes::NOT_MONOTONE
        } else {
            codes::TABLE_DATA
        };
        let what = match path {
            Some(p) => format!("in `{}`", p.value),
            None => "in the inline data".to_string(),
        };
        let mut d = Diagnostic::error(
            code,
            format!("bad data for table `{}` {what}: {e}", t.name.name),
        )
        .with_primary(t.source.span, "the table's points come from here");
        if code == codes::NOT_MONOTONE {
            d = d.with_hint("the axis values must be strictly increasing: sort the rows and remove repeated values");
        }
        self.emit(d);
    }
}

/// The 1-D method named `m` (already checked against `METHODS_1D`).
fn method1(m: &str) -> Method1 {
    match m {
        "linear" => Method1::Linear,
        "akima" => Method1::Akima,
        "pchip" => Method1::Pchip,
        _ => Method1::NaturalCubic,
    }
}
