//! Cross-checking hand-derived partial derivatives, as OpenMDAO's
//! check_partials does: the model declares analytic partials with
//! `partial d(f)/d(x) = ...`; `mdl::api::check_derivatives` compares each
//! with the exact AD value, and the AD value with a central finite
//! difference. One partial below is deliberately wrong, and the check finds
//! it: its verdict is `Disagree` (what `mdl derivs` exits 1 for).
//!
//! Run with `cargo run --release --example check_jacobian`.

use mdl::api::{DerivOptions, Interpreter, Verdict};

const MODEL: &str = r#"
model drag_partials
param S = 49.2386 [m^2]

// Dynamic pressure times area times a drag coefficient.
fn drag(rho [kg/m^3], v [m/s], cd) [N] = 0.5 * rho * v^2 * S * cd

partial d(drag)/d(rho) = 0.5 * v^2 * S * cd
partial d(drag)/d(v) = rho * v * S * cd
// Wrong on purpose: the factor 0.5 is missing.
partial d(drag)/d(cd) = rho * v^2 * S
"#;

fn main() {
    let m = Interpreter::from_str("drag_partials.mdl", MODEL, ".").unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(1)
    });
    let opts = DerivOptions {
        tol: 1e-6,
        points: 3,
        seed: 7,
    };
    let report = m.check_derivatives(&opts).expect("compiles");
    print!("{}", report.render(false));
    let bad = report.disagreements();
    println!("{} declared partial value(s) disagree with AD:", bad.len());
    for e in &bad {
        let d = e.declared.expect("only declared partials disagree here");
        println!(
            "  d({})/d({}) at point {}: declared {:.6e}, AD {:.6e}",
            e.output, e.input, report.points[e.point].index, d.value, e.ad
        );
    }
    assert_eq!(report.verdict(), Verdict::Disagree);
    assert!(
        bad.iter().all(|e| e.input == "cd"),
        "only the cd partial is wrong"
    );
}
