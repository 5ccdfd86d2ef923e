//! Every construct of docs/language.md parses to the expected AST shape;
//! spans point at the right text; operator precedence follows the table in
//! docs/language.md ("Expressions"). Reference values are the literals of the
//! inputs themselves (exact: numbers are compared with `==` after parsing
//! decimal literals, which Rust's float parser rounds correctly).

use mdl::diagnostics::{FileId, Span};
use mdl::syntax::ast::*;
use mdl::syntax::{parse_text, MdlParser, Rule};
use pest::Parser;

fn parse_ok(src: &str) -> File {
    let (f, d) = parse_text(src, FileId(0));
    assert!(d.is_empty(), "unexpected diagnostics for\n{src}\n{d:#?}");
    // The whole-file grammar rule agrees with the recovering driver.
    assert!(
        MdlParser::parse(Rule::file, src).is_ok(),
        "`file` rule rejects\n{src}"
    );
    f
}

fn text(src: &str, s: Span) -> &str {
    &src[s.start as usize..s.end as usize]
}

/// A compact S-expression of an expression, for shape checks.
fn sx(e: &Expr) -> String {
    match &e.kind {
        ExprKind::Number(v) => format!("{v}"),
        ExprKind::Quantity { value, unit } => format!("{value}[{}]", ux(unit)),
        ExprKind::Str(s) => format!("{s:?}"),
        ExprKind::Ident(i) => i.name.clone(),
        ExprKind::Field { base, field } => format!("{}.{}", sx(base), field.name),
        ExprKind::Index { base, index } => format!("{}[{}]", sx(base), sx(index)),
        ExprKind::Call { callee, args } => {
            let name: Vec<&str> = callee.segments.iter().map(|s| s.name.as_str()).collect();
            let a: Vec<String> = args
                .iter()
                .map(|a| match &a.name {
                    Some(n) => format!("{}={}", n.name, sx(&a.value)),
                    None => sx(&a.value),
                })
                .collect();
            format!("{}({})", name.join("."), a.join(", "))
        }
        ExprKind::Unary { op, operand } => format!("({:?} {})", op, sx(operand)),
        ExprKind::Binary { op, lhs, rhs } => format!("({:?} {} {})", op, sx(lhs), sx(rhs)),
        ExprKind::Compare { op, lhs, rhs } => format!("({:?} {} {})", op, sx(lhs), sx(rhs)),
        ExprKind::If { cond, then, else_ } => {
            format!("(if {} {} {})", sx(cond), sx(then), sx(else_))
        }
        ExprKind::Vector(v) => format!("[{}]", v.iter().map(sx).collect::<Vec<_>>().join(", ")),
    }
}

/// A compact form of a unit tree.
fn ux(u: &Unit) -> String {
    match &u.kind {
        UnitKind::Name(n) => n.clone(),
        UnitKind::One => "1".into(),
        UnitKind::Mul(a, b) => format!("({}*{})", ux(a), ux(b)),
        UnitKind::Div(a, b) => format!("({}/{})", ux(a), ux(b)),
        UnitKind::Pow(a, n) => format!("{}^{}", ux(a), n),
    }
}

/// The value of `let x = …` in a one-item file.
fn let_value(src: &str) -> Expr {
    let f = parse_ok(src);
    match f.items.into_iter().next() {
        Some(Item::Let(l)) => l.value,
        other => panic!("expected a let, got {other:?}"),
    }
}

fn e(src_expr: &str) -> String {
    sx(&let_value(&format!("let x = {src_expr}\n")))
}

#[test]
fn precedence_table() {
    assert_eq!(e("-x^2"), "(Neg (Pow x 2))");
    assert_eq!(e("a - b - c"), "(Sub (Sub a b) c)");
    assert_eq!(e("a / b * c"), "(Mul (Div a b) c)");
    assert_eq!(e("a^b^c"), "(Pow a (Pow b c))");
    assert_eq!(e("a + b * c ^ d"), "(Add a (Mul b (Pow c d)))");
    assert_eq!(e("-a * b"), "(Mul (Neg a) b)");
    assert_eq!(e("a * -b"), "(Mul a (Neg b))");
    assert_eq!(e("2^-x"), "(Pow 2 (Neg x))");
    assert_eq!(e("a or b and c"), "(Or a (And b c))");
    assert_eq!(e("not a < b"), "(Not (Lt a b))");
    assert_eq!(e("a + 1 <= b * 2"), "(Le (Add a 1) (Mul b 2))");
    assert_eq!(e("a == b and c != d"), "(And (Eq a b) (Ne c d))");
    assert_eq!(e("(a < b) < c"), "(Lt (Lt a b) c)");
    assert_eq!(e("-a.b^2"), "(Neg (Pow a.b 2))");
    assert_eq!(e("v[2] * w.x[1]"), "(Mul v[2] w.x[1])");
    assert_eq!(e("(a + b) * c"), "(Mul (Add a b) c)");
}

#[test]
fn if_is_lowest_and_nests_in_arithmetic() {
    assert_eq!(e("if h < 11000 then 1 else 2"), "(if (Lt h 11000) 1 2)");
    // The else branch extends as far as it can.
    assert_eq!(
        e("1 + if c then a else b + 2"),
        "(Add 1 (if c a (Add b 2)))"
    );
    assert_eq!(
        e("2 * (if c then a else b) + 1"),
        "(Add (Mul 2 (if c a b)) 1)"
    );
    assert_eq!(
        e("if a then if b then 1 else 2 else 3"),
        "(if a (if b 1 2) 3)"
    );
}

#[test]
fn chained_comparison_in_expression_is_an_error() {
    let (_, d) = parse_text("let k = a < b < c\n", FileId(0));
    assert_eq!(d.len(), 1);
    assert_eq!(d[0].code, "E009");
}

#[test]
fn literals_quantities_and_unit_trees() {
    assert_eq!(e("12"), "12");
    assert_eq!(e(".5"), "0.5");
    assert_eq!(e("5."), "5");
    assert_eq!(e("1e-3"), "0.001");
    assert_eq!(e("2.5E+4"), "25000");
    assert_eq!(e("inf"), "inf");
    assert_eq!(e("-inf"), "(Neg inf)");
    assert_eq!(e("8 [deg]"), "8[deg]");
    assert_eq!(e("9.80665 [m/s^2]"), "9.80665[(m/s^2)]");
    assert_eq!(e("1 [W/(m^2*K)]"), "1[(W/(m^2*K))]");
    assert_eq!(e("1 [J/(kg*K)]"), "1[(J/(kg*K))]");
    assert_eq!(e("1 [kg*m^2]"), "1[(kg*m^2)]");
    assert_eq!(e("1 [kg m]"), "1[(kg*m)]");
    assert_eq!(e("1 [A*h]"), "1[(A*h)]");
    assert_eq!(e("1 [1]"), "1[1]");
    assert_eq!(e("1 [1/kg]"), "1[(1/kg)]");
    assert_eq!(e("1 [s^-1]"), "1[s^-1]");
    assert_eq!(e("1 [m^(-2)]"), "1[m^-2]");
    assert_eq!(e("1 [m/s/s]"), "1[((m/s)/s)]");
    assert_eq!(e("20 [degC]"), "20[degC]");
    assert_eq!(e("[1, 2.5, 3 [m]]"), "[1, 2.5, 3[m]]");
    assert_eq!(e("[]"), "[]");
    assert_eq!(e("\"a\\\"b\\\\c\""), "\"a\\\"b\\\\c\"");
}

#[test]
fn calls_fields_and_named_arguments() {
    assert_eq!(e("vlm(w, alpha = 2 [deg])"), "vlm(w, alpha=2[deg])");
    assert_eq!(
        e("der(v) + rate(u) + rate2(u)"),
        "(Add (Add der(v) rate(u)) rate2(u))"
    );
    assert_eq!(
        e("final(climb.m) - initial(climb.h)"),
        "(Sub final(climb.m) initial(climb.h))"
    );
    assert_eq!(
        e("integral(climb, mdot1 + mdot2)"),
        "integral(climb, (Add mdot1 mdot2))"
    );
    assert_eq!(e("ptms.battery(1)"), "ptms.battery(1)");
    assert_eq!(e("f()"), "f()");
    assert_eq!(e("polar.CL_alpha"), "polar.CL_alpha");
}

#[test]
fn spans_point_at_their_text() {
    let src = "let q = 0.5 * rho0 * v0^2   // dynamic pressure\n";
    let f = parse_ok(src);
    let Item::Let(l) = &f.items[0] else { panic!() };
    assert_eq!(text(src, l.span), "let q = 0.5 * rho0 * v0^2");
    assert_eq!(text(src, l.name.span), "q");
    assert_eq!(text(src, l.value.span), "0.5 * rho0 * v0^2");
    let ExprKind::Binary { lhs, rhs, .. } = &l.value.kind else {
        panic!()
    };
    assert_eq!(text(src, lhs.span), "0.5 * rho0");
    assert_eq!(text(src, rhs.span), "v0^2");

    let src = "const g = 9.80665 [m/s^2]\n";
    let f = parse_ok(src);
    let Item::Const(c) = &f.items[0] else {
        panic!()
    };
    let ExprKind::Quantity { unit, .. } = &c.value.kind else {
        panic!()
    };
    assert_eq!(text(src, unit.span), "[m/s^2]");
    let UnitKind::Div(m, s2) = &unit.kind else {
        panic!()
    };
    assert_eq!(text(src, m.span), "m");
    assert_eq!(text(src, s2.span), "s^2");
    assert_eq!(text(src, c.value.span), "9.80665 [m/s^2]");
}

const ITEMS: &str = r#"
model demo                                  // optional, first

import "lib/ptms.mdl"
import "lib/ptms.mdl" as ptms

const g = 9.80665 [m/s^2]
param S = 49.2386 [m^2]
param S2 [m^2] = 49.2386

design A_hx [m^2] = 0.25 in [0.01, 1.0] ref 0.1
design chord[5] [m] = [1.0, 1.0, 0.87, 0.62, 0.30] in [0.1, 2.0]
design shear[n] [m] = 0 in [[0, -1, -1, -1, -1], [0, 1, 1, 1, 1]]

let q = 0.5 * rho0 * v0^2

fn drag(rho [kg/m^3], v [m/s], cd) [N] = 0.5 * rho * v^2 * S * cd
partial d(drag)/d(v) = rho * v * S * cd

table rho_t(h [m]) [kg/m^3] = csv("data/us1976_atmosphere.csv", h_m, rho_kg_m3) using akima
table thrust_t(h [m], mach) [N] = csv2d("data/j79_max_thrust.csv") using bicubic extrapolate
table ocv(soc) [V] = data([0, .1, .25, .5, .75, .9, 1], [3.5, 3.55, 3.65, 3.75, 3.9, 4.1, 4.2]) using pchip

solver { tol = 1e-8  max_iter = 300  hessian = exact }

link a.x = b.x
minimize integral(sizing, m1 + m2 + mhx) + 10 [1/kg] * m_ptms
maximize climb.tf
constraint A_hx * 2 <= S
constraint A_hx in [0.1, 0.2]
constraint 0 <= A_hx <= 1
constraint 1 >= A_hx > 0
constraint A_hx = 0.5
"#;

#[test]
fn every_top_level_item() {
    let f = parse_ok(ITEMS);
    let mut it = f.items.iter();
    declarations(&mut it, ITEMS);
    tables_to_constraints(&mut it, ITEMS);
    assert!(it.next().is_none());
}

/// The model, imports, constants, parameters, design variables, `let`,
/// functions and partials of [`ITEMS`], in order.
fn declarations(it: &mut std::slice::Iter<'_, Item>, src: &str) {
    let mut next = || it.next().expect("more items");

    let Item::Model(m) = next() else { panic!() };
    assert_eq!(m.name.name, "demo");
    let Item::Import(i) = next() else { panic!() };
    assert_eq!(
        (i.path.value.as_str(), i.alias.is_none()),
        ("lib/ptms.mdl", true)
    );
    assert_eq!(text(src, i.path.span), "\"lib/ptms.mdl\"");
    let Item::Import(i) = next() else { panic!() };
    assert_eq!(i.alias.as_ref().map(|a| a.name.as_str()), Some("ptms"));
    let Item::Const(c) = next() else { panic!() };
    assert_eq!(
        (c.name.name.as_str(), sx(&c.value)),
        ("g", "9.80665[(m/s^2)]".to_string())
    );
    let Item::Param(p) = next() else { panic!() };
    assert!(p.unit.is_none());
    let Item::Param(p) = next() else { panic!() };
    assert_eq!(
        (ux(p.unit.as_ref().unwrap()), sx(&p.value)),
        ("m^2".to_string(), "49.2386".to_string())
    );

    let Item::Design(d) = next() else { panic!() };
    assert_eq!(d.name.name, "A_hx");
    assert!(d.size.is_none());
    assert_eq!(ux(d.unit.as_ref().unwrap()), "m^2");
    assert_eq!(sx(&d.value), "0.25");
    let b = d.bounds.as_ref().unwrap();
    assert_eq!(
        (sx(&b.lo), sx(&b.hi)),
        ("0.01".to_string(), "1".to_string())
    );
    assert_eq!(sx(d.reference.as_ref().unwrap()), "0.1");
    let Item::Design(d) = next() else { panic!() };
    assert_eq!(sx(d.size.as_ref().unwrap()), "5");
    assert_eq!(text(src, d.size.as_ref().unwrap().span), "5");
    assert_eq!(ux(d.unit.as_ref().unwrap()), "m");
    assert_eq!(sx(&d.value), "[1, 1, 0.87, 0.62, 0.3]");
    let Item::Design(d) = next() else { panic!() };
    assert_eq!(sx(d.size.as_ref().unwrap()), "n");
    let b = d.bounds.as_ref().unwrap();
    assert_eq!(sx(&b.lo), "[0, (Neg 1), (Neg 1), (Neg 1), (Neg 1)]");

    let Item::Let(l) = next() else { panic!() };
    assert_eq!(l.name.name, "q");
    let Item::Fn(fun) = next() else { panic!() };
    assert_eq!(fun.name.name, "drag");
    let names: Vec<_> = fun
        .params
        .iter()
        .map(|p| (p.name.name.as_str(), p.unit.as_ref().map(ux)))
        .collect();
    assert_eq!(
        names,
        vec![
            ("rho", Some("(kg/m^3)".into())),
            ("v", Some("(m/s)".into())),
            ("cd", None)
        ]
    );
    assert_eq!(ux(fun.unit.as_ref().unwrap()), "N");
    assert_eq!(
        sx(&fun.body),
        "(Mul (Mul (Mul (Mul 0.5 rho) (Pow v 2)) S) cd)"
    );
    let Item::Partial(p) = next() else { panic!() };
    assert_eq!((p.of.name.as_str(), p.wrt.name.as_str()), ("drag", "v"));
}

/// The tables, solver settings, links, objectives and constraints of
/// [`ITEMS`], in order.
fn tables_to_constraints(it: &mut std::slice::Iter<'_, Item>, src: &str) {
    let mut next = || it.next().expect("more items");
    let Item::Table(t) = next() else { panic!() };
    assert_eq!(
        (t.name.name.as_str(), t.method.name.as_str(), t.extrapolate),
        ("rho_t", "akima", false)
    );
    let TableSourceKind::Csv { path, xcol, ycol } = &t.source.kind else {
        panic!()
    };
    assert_eq!(
        (path.value.as_str(), xcol.name.as_str(), ycol.name.as_str()),
        ("data/us1976_atmosphere.csv", "h_m", "rho_kg_m3")
    );
    let Item::Table(t) = next() else { panic!() };
    assert_eq!(t.args.len(), 2);
    assert!(t.args[1].unit.is_none());
    assert!(t.extrapolate);
    assert!(
        matches!(&t.source.kind, TableSourceKind::Csv2d { path } if path.value == "data/j79_max_thrust.csv")
    );
    let Item::Table(t) = next() else { panic!() };
    let TableSourceKind::Data { xs, ys } = &t.source.kind else {
        panic!()
    };
    assert_eq!(sx(xs), "[0, 0.1, 0.25, 0.5, 0.75, 0.9, 1]");
    assert!(matches!(&ys.kind, ExprKind::Vector(v) if v.len() == 7));

    let Item::Solver(s) = next() else { panic!() };
    let kv: Vec<_> = s
        .settings
        .iter()
        .map(|s| (s.key.name.as_str(), sx(&s.value)))
        .collect();
    assert_eq!(
        kv,
        vec![
            ("tol", "0.00000001".to_string()),
            ("max_iter", "300".into()),
            ("hessian", "exact".into())
        ]
    );

    let Item::Link(l) = next() else { panic!() };
    assert_eq!(
        (sx(&l.lhs), sx(&l.rhs)),
        ("a.x".to_string(), "b.x".to_string())
    );
    let Item::Objective(o) = next() else { panic!() };
    assert_eq!(o.sense, Sense::Minimize);
    assert_eq!(
        sx(&o.expr),
        "(Add integral(sizing, (Add (Add m1 m2) mhx)) (Mul 10[(1/kg)] m_ptms))"
    );
    let Item::Objective(o) = next() else { panic!() };
    assert_eq!(o.sense, Sense::Maximize);

    let Item::Constraint(c) = next() else {
        panic!()
    };
    assert!(matches!(
        &c.constraint.kind,
        ConstraintKind::Compare { op: CmpOp::Le, .. }
    ));
    assert_eq!(text(src, c.constraint.span), "A_hx * 2 <= S");
    let Item::Constraint(c) = next() else {
        panic!()
    };
    assert!(matches!(&c.constraint.kind, ConstraintKind::In { .. }));
    let Item::Constraint(c) = next() else {
        panic!()
    };
    let ConstraintKind::Chain {
        lo,
        lo_op,
        expr,
        hi_op,
        hi,
    } = &c.constraint.kind
    else {
        panic!()
    };
    assert_eq!(
        (sx(lo), *lo_op, sx(expr), *hi_op, sx(hi)),
        ("0".into(), CmpOp::Le, "A_hx".into(), CmpOp::Le, "1".into())
    );
    let Item::Constraint(c) = next() else {
        panic!()
    };
    // `1 >= A_hx > 0` is stored as `0 < A_hx <= 1`.
    let ConstraintKind::Chain {
        lo,
        lo_op,
        hi_op,
        hi,
        ..
    } = &c.constraint.kind
    else {
        panic!()
    };
    assert_eq!(
        (sx(lo), *lo_op, *hi_op, sx(hi)),
        ("0".into(), CmpOp::Lt, CmpOp::Le, "1".into())
    );
    let Item::Constraint(c) = next() else {
        panic!()
    };
    assert!(matches!(
        &c.constraint.kind,
        ConstraintKind::Compare { op: CmpOp::Eq, .. }
    ));
}

const CLIMB: &str = r#"
phase climb {
    time t [s] initial 0 duration in [50, 400] guess 300 ref 100
    state h [m] initial 100 final 20000 in [100, 20000] ref 2e4 defect_ref 2e4
    state v [m/s] initial 135.964 final free in [10, inf] guess 135.964 to 300
    control alpha [deg] in [-8, 8] guess 0              // node-wise
    control gamma [rad] bspline(points = 10, order = 4) in [-0.5, 0.5]
    control P [kW] nodes(continuity = true, rate_continuity = false) in [0, 40]
    algebraic beta [rad] in [-10 [deg], 20 [deg]] guess 2 [deg]
    param S = 15.5 [m^2]

    let M = v / us1976_a(h)
    der h = v * sin(gamma)
    solve beta from 0 = T * sin(beta) + L - m * g * cos(gamma)
    path M in [0.1, 1.8]
    path der(v) <= 3 [m/s^2]
    path rate(gamma) in [-0.1, 0.1]
    initial rate(gamma) = 0
    final M = 1.0
    output CL = CLa * alpha
    transcription radau(segments = 15, order = 3)
}
"#;

#[test]
fn every_phase_entry() {
    let f = parse_ok(CLIMB);
    let Item::Phase(p) = &f.items[0] else {
        panic!()
    };
    assert_eq!(p.name.name, "climb");
    assert_eq!(p.entries.len(), 18);
    let src = CLIMB;
    let PhaseEntry::Time(t) = &p.entries[0] else {
        panic!()
    };
    assert!(
        matches!(&t.attrs.initial, Some(BoundarySpec { kind: BoundaryKind::Fixed(e), .. }) if sx(e) == "0")
    );
    let Some(BoundarySpec {
        kind: BoundaryKind::Range(b),
        ..
    }) = &t.attrs.duration
    else {
        panic!()
    };
    assert_eq!(
        (sx(&b.lo), sx(&b.hi)),
        ("50".to_string(), "400".to_string())
    );
    let Some(Guess {
        kind: GuessKind::Values { from, to: None },
        ..
    }) = &t.attrs.guess
    else {
        panic!("{:?}", t.attrs.guess)
    };
    assert_eq!(sx(from), "300");
    assert_eq!(sx(t.attrs.reference.as_ref().unwrap()), "100");
    assert_eq!(
        text(src, t.span),
        "time t [s] initial 0 duration in [50, 400] guess 300 ref 100"
    );

    let PhaseEntry::State(h) = &p.entries[1] else {
        panic!()
    };
    assert!(
        matches!(&h.attrs.final_, Some(BoundarySpec { kind: BoundaryKind::Fixed(e), .. }) if sx(e) == "20000")
    );
    assert!(h.attrs.bounds.is_some());
    assert_eq!(sx(h.attrs.defect_ref.as_ref().unwrap()), "20000");
    let PhaseEntry::State(v) = &p.entries[2] else {
        panic!()
    };
    assert!(matches!(
        &v.attrs.final_,
        Some(BoundarySpec {
            kind: BoundaryKind::Free,
            ..
        })
    ));
    assert_eq!(sx(&v.attrs.bounds.as_ref().unwrap().hi), "inf");
    let Some(Guess {
        kind: GuessKind::Values { from, to },
        ..
    }) = &v.attrs.guess
    else {
        panic!("{:?}", v.attrs.guess)
    };
    assert_eq!(
        (sx(from), to.as_ref().map(sx)),
        ("135.964".to_string(), Some("300".to_string()))
    );

    let PhaseEntry::Control(a) = &p.entries[3] else {
        panic!()
    };
    assert_eq!(text(src, a.span), "control alpha [deg] in [-8, 8] guess 0");
    assert!(a.attrs.param.is_none());
    let PhaseEntry::Control(gm) = &p.entries[4] else {
        panic!()
    };
    let cp = gm.attrs.param.as_ref().unwrap();
    assert_eq!(cp.kind, ControlParamKind::Bspline);
    assert_eq!(
        cp.args
            .iter()
            .map(|a| a.name.as_ref().unwrap().name.as_str())
            .collect::<Vec<_>>(),
        ["points", "order"]
    );
    let PhaseEntry::Control(pw) = &p.entries[5] else {
        panic!()
    };
    assert_eq!(
        pw.attrs.param.as_ref().unwrap().kind,
        ControlParamKind::Nodes
    );
    let PhaseEntry::Algebraic(b) = &p.entries[6] else {
        panic!()
    };
    assert_eq!(sx(&b.attrs.bounds.as_ref().unwrap().lo), "(Neg 10[deg])");
    assert!(matches!(&p.entries[7], PhaseEntry::Param(x) if x.name.name == "S"));
    assert!(matches!(&p.entries[8], PhaseEntry::Let(x) if sx(&x.value) == "(Div v us1976_a(h))"));
    let PhaseEntry::Der(d) = &p.entries[9] else {
        panic!()
    };
    assert_eq!(
        (d.state.name.as_str(), sx(&d.value)),
        ("h", "(Mul v sin(gamma))".to_string())
    );
    let PhaseEntry::Solve(s) = &p.entries[10] else {
        panic!()
    };
    assert_eq!((s.var.name.as_str(), sx(&s.lhs)), ("beta", "0".to_string()));
    assert_eq!(
        text(src, s.rhs.span),
        "T * sin(beta) + L - m * g * cos(gamma)"
    );
    assert!(matches!(
        &p.entries[11],
        PhaseEntry::Path(Constraint {
            kind: ConstraintKind::In { .. },
            ..
        })
    ));
    let PhaseEntry::Path(c) = &p.entries[12] else {
        panic!()
    };
    let ConstraintKind::Compare { lhs, op, rhs } = &c.kind else {
        panic!()
    };
    assert_eq!(
        (sx(lhs), *op, sx(rhs)),
        ("der(v)".to_string(), CmpOp::Le, "3[(m/s^2)]".to_string())
    );
    let PhaseEntry::Boundary(bc) = &p.entries[14] else {
        panic!()
    };
    assert_eq!(bc.at, BoundaryAt::Initial);
    let PhaseEntry::Boundary(bc) = &p.entries[15] else {
        panic!()
    };
    assert_eq!(bc.at, BoundaryAt::Final);
    assert!(matches!(&p.entries[16], PhaseEntry::Output(o) if o.name.name == "CL"));
    let PhaseEntry::Transcription(tr) = &p.entries[17] else {
        panic!()
    };
    assert_eq!(tr.method.name, "radau");
    assert_eq!(tr.args.len(), 2);
}

#[test]
fn declaration_then_boundary_constraint_on_next_line() {
    // A newline ends a declaration: the `initial` on the next line is a
    // boundary constraint, not a second attribute.
    let f = parse_ok("phase p {\n state x [m] initial 0\n initial x + 1 = 2\n}\n");
    let Item::Phase(p) = &f.items[0] else {
        panic!()
    };
    assert_eq!(p.entries.len(), 2);
    assert!(matches!(&p.entries[1], PhaseEntry::Boundary(b) if b.at == BoundaryAt::Initial));
}

#[test]
fn brachistochrone_model_from_design() {
    let src = r#"
// models/brachistochrone.mdl
model brachistochrone

const g = 9.80665 [m/s^2]

phase descent {
    time    t [s]      duration free in [0.5, 10]
    state   x [m]      initial 0    final 10
    state   y [m]      initial 10   final 5
    state   v [m/s]    initial 0
    control theta [rad] in [0.01, 3.13]

    der x = v * sin(theta)
    der y = -v * cos(theta)
    der v = g * cos(theta)

    transcription radau(segments = 10, order = 3)
}

minimize descent.duration
"#;
    let f = parse_ok(src);
    assert_eq!(f.items.len(), 4);
    let Item::Phase(p) = &f.items[2] else {
        panic!()
    };
    assert_eq!(p.entries.len(), 9);
    let PhaseEntry::Time(t) = &p.entries[0] else {
        panic!()
    };
    // `duration free in [a, b]`: a free duration within the bounds.
    let Some(BoundarySpec {
        kind: BoundaryKind::Range(b),
        ..
    }) = &t.attrs.duration
    else {
        panic!()
    };
    assert_eq!(
        (sx(&b.lo), sx(&b.hi)),
        ("0.5".to_string(), "10".to_string())
    );
    let PhaseEntry::Der(d) = &p.entries[6] else {
        panic!()
    };
    assert_eq!(sx(&d.value), "(Mul (Neg v) cos(theta))");
    let Item::Objective(o) = &f.items[3] else {
        panic!()
    };
    assert_eq!(sx(&o.expr), "descent.duration");
    assert_eq!(text(src, p.span).lines().next(), Some("phase descent {"));
    assert!(text(src, p.span).ends_with('}'));
}

#[test]
fn bryson_min_time_climb_style_phase() {
    let src = r#"
const mu = 3.986e14 [m^3/s^2]
table thrust_t(h [m], mach) [N] = csv2d("data/bryson_thrust.csv") using bicubic
phase climb {
    time t [s] initial 0 duration in [50, 400] guess 350
    state r [m] initial 0 final free in [0, 1e6]
    state h [m] initial 100 final 20000 in [0, 20000] ref 1e4
    state v [m/s] initial 135.964 final 295.092 in [10, 500] ref 1e2
    state gam [rad] initial 0 final 0 in [-89 [deg], 89 [deg]]
    state m [kg] initial 19030.468 in [10, 19030.468] ref 1e3
    control alpha [rad] in [-8 [deg], 8 [deg]] guess 0 to 2 [deg]
    let rho = us1976_rho(h)
    let M = v / us1976_a(h)
    let q = 0.5 * rho * v^2
    let CLa = if M < 1.15 then 3.44 + 1 / cos(atan(M))
              else 3.44 + 1 / sqrt(M^2 - 1)
    let T = thrust_t(h, M)
    der r = v * cos(gam)
    der h = v * sin(gam)
    der v = (T * cos(alpha) - q * S * CD) / m - g * sin(gam)
    der gam = (T * sin(alpha) + q * S * CLa * alpha) / (m * v)
              - g * cos(gam) / v
    der m = -T / (g * Isp)
    path M in [0.1, 1.8]
    final M = 1.0
    transcription radau(segments = 20,
                        order = 3)
}
minimize climb.duration
"#;
    let f = parse_ok(src);
    let Item::Phase(p) = &f.items[2] else {
        panic!()
    };
    assert_eq!(p.entries.len(), 20);
    let PhaseEntry::Let(cla) = &p.entries[10] else {
        panic!()
    };
    assert!(matches!(cla.value.kind, ExprKind::If { .. }));
    let PhaseEntry::Der(dg) = &p.entries[15] else {
        panic!()
    };
    assert_eq!(dg.state.name, "gam");
    assert!(matches!(
        &dg.value.kind,
        ExprKind::Binary { op: BinOp::Sub, .. }
    ));
    assert!(text(src, dg.value.span).ends_with("- g * cos(gam) / v"));
}

#[test]
fn static_block() {
    let src = r#"
static aero {
    wing w {
        span = 20 [m]
        chord = bspline(chord, knots = [0, 0, 0, 0, 0.5, 1, 1, 1, 1])
        xshear = bspline(shear)
        twist = linear(0 [deg], -2 [deg])
        mesh = panels(spanwise = 20, chordwise = 2, spacing = cosine)
    }
    let a1 = vlm(w, alpha = 2 [deg])
    let a2 = vlm(w, alpha = 6 [deg])
    let polar = polar_fit(a1, a2)
    param e = 0.9
    constraint w.area >= 14 [m^2]
    output CLa = polar.CL_alpha          // usable in phases as aero.CLa
}
"#;
    let f = parse_ok(src);
    let Item::Static(s) = &f.items[0] else {
        panic!()
    };
    assert_eq!(s.name.name, "aero");
    assert_eq!(s.entries.len(), 7);
    let StaticEntry::Object(w) = &s.entries[0] else {
        panic!()
    };
    assert_eq!(
        (w.kind.name.as_str(), w.name.name.as_str(), w.fields.len()),
        ("wing", "w", 5)
    );
    assert_eq!(sx(&w.fields[3].value), "linear(0[deg], (Neg 2[deg]))");
    assert_eq!(
        sx(&w.fields[4].value),
        "panels(spanwise=20, chordwise=2, spacing=cosine)"
    );
    let StaticEntry::Constraint(c) = &s.entries[5] else {
        panic!()
    };
    assert!(matches!(
        &c.constraint.kind,
        ConstraintKind::Compare { op: CmpOp::Ge, .. }
    ));
    let StaticEntry::Output(o) = &s.entries[6] else {
        panic!()
    };
    assert_eq!(text(src, o.span), "output CLa = polar.CL_alpha");
}

#[test]
fn component_and_graph() {
    let src = r#"
component cold_plate(A [m^2], t = 6 [mm], h = 200 [W/(m^2*K)]) {
    input mdot [kg/s]
    param cp = 4180 [J/(kg*K)]
    vertex wall : temperature capacitance = (m_comp + 2700 [kg/m^3] * A * t) * 900 [J/(kg*K)] initial theta0
    vertex fluid : temperature capacitance = 0 in [250 [K], 350 [K]]
    port inlet : temperature
    port outlet : temperature = fluid
    edge conv : wall -> fluid = h * A * (wall - fluid)
    edge adv : inlet -> fluid = mdot * cp * inlet
    output q = h * A * (wall - fluid)
}

graph thermal in climb {
    plate1 = cold_plate(A = A1, mdot = m1)
    tank = tank(m = m_tank)
    connect tank.out -> plate1.inlet
    external ambient : temperature = isa_T(h) + 20 [K]
    source Q_gen : gen.wall = 0.06 * P_g
    let P_g = 10 [kW]
}
"#;
    let f = parse_ok(src);
    let Item::Component(c) = &f.items[0] else {
        panic!()
    };
    assert_eq!(c.name.name, "cold_plate");
    assert_eq!(c.params.len(), 3);
    assert!(c.params[0].default.is_none());
    assert_eq!(sx(c.params[1].default.as_ref().unwrap()), "6[mm]");
    assert!(c.params[2].unit.is_none());
    assert_eq!(c.entries.len(), 9);
    let ComponentEntry::Vertex(w) = &c.entries[2] else {
        panic!()
    };
    assert_eq!(
        (w.name.name.as_str(), w.domain.name.as_str()),
        ("wall", "temperature")
    );
    assert!(w.capacitance.is_some());
    assert_eq!(sx(w.initial.as_ref().unwrap()), "theta0");
    let ComponentEntry::Vertex(fl) = &c.entries[3] else {
        panic!()
    };
    assert!(fl.bounds.is_some());
    let ComponentEntry::Port(p) = &c.entries[4] else {
        panic!()
    };
    assert!(p.vertex.is_none());
    let ComponentEntry::Port(p) = &c.entries[5] else {
        panic!()
    };
    assert_eq!(p.vertex.as_ref().unwrap().name, "fluid");
    let ComponentEntry::Edge(e) = &c.entries[6] else {
        panic!()
    };
    assert_eq!(
        (e.from.name.as_str(), e.to.name.as_str()),
        ("wall", "fluid")
    );

    let Item::Graph(g) = &f.items[1] else {
        panic!()
    };
    assert_eq!(
        (g.name.name.as_str(), g.phase.name.as_str()),
        ("thermal", "climb")
    );
    assert_eq!(g.entries.len(), 6);
    let GraphEntry::Instance(i) = &g.entries[0] else {
        panic!()
    };
    assert_eq!(
        (
            i.name.name.as_str(),
            i.component.segments[0].name.as_str(),
            i.args.len()
        ),
        ("plate1", "cold_plate", 2)
    );
    let GraphEntry::Connect(cn) = &g.entries[2] else {
        panic!()
    };
    let seg = |p: &Path| {
        p.segments
            .iter()
            .map(|s| s.name.clone())
            .collect::<Vec<_>>()
            .join(".")
    };
    assert_eq!(
        (seg(&cn.from), seg(&cn.to)),
        ("tank.out".to_string(), "plate1.inlet".to_string())
    );
    let GraphEntry::External(x) = &g.entries[3] else {
        panic!()
    };
    assert_eq!(x.domain.name, "temperature");
    let GraphEntry::Source(s) = &g.entries[4] else {
        panic!()
    };
    assert_eq!(seg(&s.target), "gen.wall");
}

#[test]
fn separators_comments_and_line_continuations() {
    let src = "/* header\n comment */ const a = 1; const b = 2 // two\nlet c = a +\n    b *\n    2\nlet v = [1,\n 2,\n 3,\n]\nphase p { der x = 1; der y = 2 }\n";
    let f = parse_ok(src);
    assert_eq!(f.items.len(), 5);
    let Item::Let(c) = &f.items[2] else { panic!() };
    assert_eq!(sx(&c.value), "(Add a (Mul b 2))");
    let Item::Phase(p) = &f.items[4] else {
        panic!()
    };
    assert_eq!(p.entries.len(), 2);
}

#[test]
fn empty_and_comment_only_files() {
    assert!(parse_ok("").items.is_empty());
    assert!(parse_ok("// nothing\n/* at all */\n\n").items.is_empty());
}

#[test]
fn min_time_climb_model_from_main() {
    // The coordinator's model of Bryson's minimum time to climb (models/min_time_climb.mdl).
    let src = include_str!("../data/syntax_min_time_climb.mdl");
    let f = parse_ok(src);
    let phase = f.items.iter().find_map(|i| {
        if let Item::Phase(p) = i {
            Some(p)
        } else {
            None
        }
    });
    let p = phase.expect("the climb phase");
    let ders = p
        .entries
        .iter()
        .filter(|e| matches!(e, PhaseEntry::Der(_)))
        .count();
    assert_eq!(ders, 5);
    let PhaseEntry::Control(a) = p
        .entries
        .iter()
        .find(|e| matches!(e, PhaseEntry::Control(_)))
        .unwrap()
    else {
        panic!()
    };
    assert_eq!(
        a.attrs.param.as_ref().map(|c| c.kind),
        Some(ControlParamKind::Nodes)
    );
}

#[test]
fn every_model_in_the_tree_parses() {
    // Whatever models/*.mdl the checkout holds must parse without syntax errors.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
    for entry in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let path = entry.path();
        if path.extension().is_some_and(|x| x == "mdl") {
            let src = std::fs::read_to_string(&path).expect("readable model");
            let (_, d) = parse_text(&src, FileId(0));
            assert!(d.is_empty(), "{}: {d:#?}", path.display());
        }
    }
}

#[test]
fn constraint_sides_may_continue_on_the_next_line() {
    let f = parse_ok("constraint a + b\n    <= c\nconstraint 0 <=\n    x\n");
    assert_eq!(f.items.len(), 2);
}
