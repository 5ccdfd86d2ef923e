//! The transcription on hand-built IR (independent of the parser):
//! - the NLP's sparse constraint Jacobian and Lagrangian Hessian against
//!   central finite differences of its own constraint values / gradients;
//! - collocation accuracy on x' = x cos(t), x(0) = 1 (closed form
//!   x = exp(sin t)): the final-state error falls at the expected order as
//!   segments double, for Radau and Gauss–Lobatto.

use mdl::diagnostics::Span;
use mdl::ir::*;
use mdl::ocp::transcribe::{transcribe, GridOverride};
use mdl::solve::{Nlp, PrintLevel, Sqp, SqpSettings};

fn base_model() -> Model {
    Model {
        name: "test".into(),
        exprs: ExprArena::new(),
        params: vec![],
        designs: vec![],
        tables: vec![],
        functions: vec![],
        partials: vec![],
        constraints: vec![],
        phases: vec![],
        linkages: vec![],
        objective: None,
        solver: SolverSettings::default(),
        components: vec![],
        graphs: vec![],
        statics: vec![],
    }
}

fn transcription(kind: TranscriptionKind, segments: usize, order: usize) -> Transcription {
    Transcription {
        kind,
        segments,
        order,
        segment_ends: None,
        segment_orders: None,
    }
}

fn state(name: &str, rate: ExprId, initial: Bounds, final_: Bounds, guess: (f64, f64)) -> State {
    State {
        name: name.into(),
        unit: "1".into(),
        display: DisplayUnit::si("1"),
        bounds: Bounds::FREE,
        initial,
        final_,
        guess: Guess::line(guess.0, guess.1),
        reference: 1.0,
        ref0: 0.0,
        defect_ref: 1.0,
        rate,
        span: Span::default(),
        rate_span: Span::default(),
    }
}

/// x' = x cos(t) on t in [0, 2], x(0) = 1; minimise x(tf) (fully determined).
fn growth_model(kind: TranscriptionKind, segments: usize, order: usize) -> Model {
    let mut m = base_model();
    let e = &mut m.exprs;
    let x = e.var(VarRef::State(0));
    let t = e.var(VarRef::Time);
    let ct = e.unary(UnOp::Cos, t);
    let rate = e.binary(BinOp::Mul, x, ct);
    let xf = e.var(VarRef::State(0));
    m.phases.push(Phase {
        name: "p".into(),
        time: TimeSpec {
            name: "t".into(),
            t0: Bounds::fixed(0.0),
            t0_guess: 0.0,
            duration: Bounds::fixed(2.0),
            duration_guess: 2.0,
            reference: 1.0,
            unit: "s".into(),
            display: DisplayUnit::si("s"),
        },
        states: vec![state(
            "x",
            rate,
            Bounds::fixed(1.0),
            Bounds::FREE,
            (1.0, 2.0),
        )],
        controls: vec![],
        algebraics: vec![],
        constraints: vec![],
        outputs: vec![],
        transcription: transcription(kind, segments, order),
        span: Span::default(),
    });
    m.objective = Some(Objective {
        maximize: false,
        terms: vec![ObjectiveTerm::Boundary {
            phase: 0,
            at: Where::Final,
            expr: xf,
            weight: 1.0,
        }],
        label: "final x".into(),
        unit: "1".into(),
        display: DisplayUnit::si("1"),
        span: Span::default(),
    });
    m
}

/// A brachistochrone-like problem with a control, a free duration, an
/// algebraic variable (z = v^2, residual z - v^2) and a path constraint,
/// to exercise every kind of row.
fn rich_model(kind: TranscriptionKind) -> Model {
    let mut m = base_model();
    let e = &mut m.exprs;
    let v = e.var(VarRef::State(2));
    let th = e.var(VarRef::Control(0));
    let s = e.unary(UnOp::Sin, th);
    let c = e.unary(UnOp::Cos, th);
    let rx = e.binary(BinOp::Mul, v, s);
    let vc = e.binary(BinOp::Mul, v, c);
    let ry = e.unary(UnOp::Neg, vc);
    let g = e.constant(9.80665);
    let rv = e.binary(BinOp::Mul, g, c);
    let z = e.var(VarRef::Algebraic(0));
    let v2 = e.push(ExprNode::Powi(v, 2));
    let res = e.binary(BinOp::Sub, z, v2);
    let rate = e.var(VarRef::ControlRate(0));
    let rate2 = e.push(ExprNode::Powi(rate, 2));
    let zr = e.binary(BinOp::Add, z, rate2);
    let dur = e.var(VarRef::Duration);
    let mk = |n: &str, r, i, f| state(n, r, i, f, (0.0, 1.0));
    m.phases.push(Phase {
        name: "p".into(),
        time: TimeSpec {
            name: "t".into(),
            t0: Bounds::fixed(0.0),
            t0_guess: 0.0,
            duration: Bounds {
                lower: 0.5,
                upper: 10.0,
            },
            duration_guess: 2.0,
            reference: 1.0,
            unit: "s".into(),
            display: DisplayUnit::si("s"),
        },
        states: vec![
            mk("x", rx, Bounds::fixed(0.0), Bounds::fixed(10.0)),
            mk("y", ry, Bounds::fixed(10.0), Bounds::fixed(5.0)),
            mk("v", rv, Bounds::fixed(0.0), Bounds::FREE),
        ],
        controls: vec![Control {
            name: "theta".into(),
            unit: "rad".into(),
            display: DisplayUnit::si("rad"),
            bounds: Bounds {
                lower: 0.01,
                upper: 3.13,
            },
            param: ControlParam::NodeWise {
                continuity: true,
                rate_continuity: true,
            },
            guess: Guess::line(0.1, 2.0),
            reference: 1.0,
            ref0: 0.0,
            span: Span::default(),
        }],
        algebraics: vec![Algebraic {
            name: "z".into(),
            unit: "1".into(),
            display: DisplayUnit::si("1"),
            bounds: Bounds::FREE,
            guess: Guess::line(0.0, 100.0),
            reference: 10.0,
            ref0: 0.0,
            residual: res,
            residual_ref: 10.0,
            span: Span::default(),
        }],
        constraints: vec![Constraint {
            label: "z + rate(theta)^2 <= 200".into(),
            expr: zr,
            bounds: Bounds {
                lower: f64::NEG_INFINITY,
                upper: 200.0,
            },
            at: Where::Path,
            reference: 100.0,
            span: Span::default(),
        }],
        outputs: vec![],
        transcription: transcription(kind, 4, 3),
        span: Span::default(),
    });
    m.objective = Some(Objective {
        maximize: false,
        terms: vec![ObjectiveTerm::Boundary {
            phase: 0,
            at: Where::Final,
            expr: dur,
            weight: 1.0,
        }],
        label: "duration".into(),
        unit: "s".into(),
        display: DisplayUnit::si("s"),
        span: Span::default(),
    });
    m
}

fn test_point(nlp: &dyn Nlp) -> Vec<f64> {
    let n = nlp.n();
    let mut x = vec![0.0; n];
    nlp.initial_point(&mut x);
    let (mut lo, mut hi) = (vec![0.0; n], vec![0.0; n]);
    nlp.variable_bounds(&mut lo, &mut hi);
    // Perturb deterministically, staying inside the bounds.
    for (i, xi) in x.iter_mut().enumerate() {
        *xi += 0.05 * ((i as f64 * 1.7).sin());
        *xi = xi.clamp(lo[i], hi[i]);
    }
    x
}

/// Reference: central finite differences of the NLP's own constraint values
/// (step 1e-6), relative tolerance 1e-6 on entries above 1e-6.
#[test]
fn jacobian_matches_finite_differences() {
    for kind in [TranscriptionKind::Radau, TranscriptionKind::GaussLobatto] {
        let model = rich_model(kind);
        let mut tr = transcribe(&model, &GridOverride::default()).expect("transcribes");
        let nlp = &mut tr.nlp;
        let (n, m) = (nlp.n(), nlp.m());
        let x = test_point(nlp);
        let (rows, cols) = nlp.jacobian_structure();
        let mut vals = vec![0.0; rows.len()];
        nlp.jacobian_values(&x, &mut vals);
        let mut dense = vec![vec![0.0; n]; m];
        for (e, (&r, &c)) in rows.iter().zip(&cols).enumerate() {
            dense[r][c] += vals[e];
        }
        let h = 1e-6;
        for j in 0..n {
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[j] += h;
            xm[j] -= h;
            let (mut cp, mut cm) = (vec![0.0; m], vec![0.0; m]);
            nlp.constraints(&xp, &mut cp);
            nlp.constraints(&xm, &mut cm);
            for r in 0..m {
                let fd = (cp[r] - cm[r]) / (2.0 * h);
                let ad = dense[r][j];
                let err = (fd - ad).abs() / ad.abs().max(1.0);
                assert!(
                    err < 1e-6,
                    "{kind:?}: d c[{r}] / d x[{j}]: AD {ad}, FD {fd}"
                );
            }
        }
        // The gradient too.
        let mut g = vec![0.0; n];
        nlp.gradient(&x, &mut g);
        for j in 0..n {
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[j] += h;
            xm[j] -= h;
            let fd = (nlp.objective(&xp) - nlp.objective(&xm)) / (2.0 * h);
            assert!(
                (fd - g[j]).abs() < 1e-6 * g[j].abs().max(1.0),
                "gradient {j}: AD {} FD {fd}",
                g[j]
            );
        }
    }
}

/// Reference: central differences of the AD Lagrangian gradient
/// (∇f + Jᵀλ), relative tolerance 1e-5.
#[test]
fn hessian_matches_finite_differences_of_the_lagrangian_gradient() {
    for kind in [TranscriptionKind::Radau, TranscriptionKind::GaussLobatto] {
        let model = rich_model(kind);
        let mut tr = transcribe(&model, &GridOverride::default()).expect("transcribes");
        tr.nlp.set_convexify(mdl::ocp::structured::Convexify::None);
        let nlp = &mut tr.nlp;
        let (n, m) = (nlp.n(), nlp.m());
        let x = test_point(nlp);
        let lambda: Vec<f64> = (0..m).map(|r| ((r as f64) * 0.37).cos()).collect();
        let sigma = 0.7;
        let (rows, cols) = nlp.jacobian_structure();
        let grad_l = |nlp: &mut dyn Nlp, x: &[f64]| -> Vec<f64> {
            let mut g = vec![0.0; n];
            nlp.gradient(x, &mut g);
            g.iter_mut().for_each(|v| *v *= sigma);
            let mut vals = vec![0.0; rows.len()];
            nlp.jacobian_values(x, &mut vals);
            for (e, (&r, &c)) in rows.iter().zip(&cols).enumerate() {
                g[c] += lambda[r] * vals[e];
            }
            g
        };
        let (hr, hc) = nlp.hessian_structure();
        let mut hv = vec![0.0; hr.len()];
        nlp.hessian_values(&x, sigma, &lambda, &mut hv);
        let mut dense = vec![vec![0.0; n]; n];
        for (e, (&r, &c)) in hr.iter().zip(&hc).enumerate() {
            assert!(r >= c, "Hessian pattern must be the lower triangle");
            dense[r][c] += hv[e];
            if r != c {
                dense[c][r] += hv[e];
            }
        }
        let h = 1e-6;
        for j in 0..n {
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[j] += h;
            xm[j] -= h;
            let gp = grad_l(nlp, &xp);
            let gm = grad_l(nlp, &xm);
            for i in 0..n {
                let fd = (gp[i] - gm[i]) / (2.0 * h);
                let err = (fd - dense[i][j]).abs() / dense[i][j].abs().max(1.0);
                assert!(
                    err < 1e-5,
                    "{kind:?}: H[{i}][{j}]: AD {}, FD {fd}",
                    dense[i][j]
                );
            }
        }
    }
}

fn final_error(kind: TranscriptionKind, segments: usize, order: usize) -> f64 {
    let model = growth_model(kind, segments, order);
    let mut tr = transcribe(&model, &GridOverride::default()).expect("transcribes");
    let settings = SqpSettings {
        print_level: PrintLevel::Silent,
        tol: 1e-12,
        constr_viol_tol: 1e-13,
        ..SqpSettings::default()
    };
    let sol = Sqp::new(settings).expect("settings").solve(&mut tr.nlp);
    assert!(
        sol.status.is_success(),
        "{kind:?} {segments}x{order}: {:?}",
        sol.status
    );
    let full = tr.nlp.reduction().expand(&sol.x);
    let last = tr.phases[0].nodes.len() - 1;
    let xf = mdl::ocp::transcribe::eval_map(&tr.phases[0].states[0][last], &full);
    (xf - (2.0f64).sin().exp()).abs()
}

/// Reference: the closed form x(2) = exp(sin 2). Radau of order 3 is a
/// 5th-order method at the segment ends (Garg et al. 2010: degree 2n − 1), and
/// Hermite–Simpson (Gauss–Lobatto of order 3) 4th order: doubling the segments
/// must divide the error by at least 2^(p − 0.5).
#[test]
fn collocation_error_falls_at_the_expected_order() {
    for (kind, order, p) in [
        (TranscriptionKind::Radau, 3, 5.0),
        (TranscriptionKind::GaussLobatto, 3, 4.0),
    ] {
        let errs: Vec<f64> = [2, 4, 8]
            .iter()
            .map(|&s| final_error(kind, s, order))
            .collect();
        for w in errs.windows(2) {
            let rate = (w[0] / w[1]).log2();
            assert!(
                rate > p - 0.5,
                "{kind:?}: errors {errs:?}, observed order {rate:.2} < {p} - 0.5"
            );
        }
    }
}

/// B1 on hand-built IR. Reference: the analytic cycloid, tf = 1.80162 s
/// (benchmarks.md B1); tolerance 1e-4 s on 10 segments of order 3.
#[test]
fn brachistochrone_from_hand_built_ir() {
    for kind in [TranscriptionKind::Radau, TranscriptionKind::GaussLobatto] {
        let mut model = rich_model(kind);
        // Drop the algebraic variable and the path constraint: plain B1.
        model.phases[0].algebraics.clear();
        model.phases[0].constraints.clear();
        model.phases[0].transcription = transcription(kind, 10, 3);
        let mut tr = transcribe(&model, &GridOverride::default()).expect("transcribes");
        eprintln!(
            "n {} m {} jac nnz {} hess nnz {}",
            tr.nlp.n(),
            tr.nlp.m(),
            tr.nlp.jacobian_structure().0.len(),
            tr.nlp.hessian_structure().0.len()
        );
        let settings = SqpSettings {
            print_level: PrintLevel::Silent,
            ..SqpSettings::default()
        };
        let sol = Sqp::new(settings).expect("settings").solve(&mut tr.nlp);
        assert!(sol.status.is_success(), "{kind:?}: {:?}", sol.status);
        let full = tr.nlp.reduction().expand(&sol.x);
        let tf = mdl::ocp::transcribe::eval_map(&tr.phases[0].duration, &full);
        eprintln!("{kind:?}: tf = {tf:.6}, {}", sol.info);
        assert!((tf - 1.80162).abs() < 1e-4, "{kind:?}: tf = {tf}");
    }
}
