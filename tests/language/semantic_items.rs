//! Imports, objectives, links, solver settings, partials, graphs: what the
//! checker records in the IR, and that a failed item does not cascade.

use crate::common::load;
use mdl::ir::{Bounds, ObjectiveTerm, SettingValue, Where};
use std::path::{Path, PathBuf};

fn load_in(dir: &Path, src: &str) -> Result<mdl::app::Loaded, Vec<&'static str>> {
    mdl::app::load_str("test.mdl", src, dir)
        .map_err(|f| f.diagnostics.iter().map(|d| d.code).collect())
}

/// A fresh directory under the system temp dir holding the given files.
fn temp_dir(tag: &str, files: &[(&str, &str)]) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mdl_semantic_{tag}_{}", std::process::id()));
    std::fs::create_dir_all(d.join("lib")).expect("temp dir");
    for (name, text) in files {
        std::fs::write(d.join(name), text).expect("write");
    }
    d
}

const PHASE: &str = "phase f {\n time t [s] initial 0 duration in [1, 10]\n state x [m] initial 0\n\
 state m [kg] initial 10\n control u [m/s] in [0, 1]\n der x = u\n der m = -0.1 [kg/s] * u * 1 [s/m]\n\
 transcription radau(segments = 2, order = 3)\n}\n";

#[test]
fn imports_plain_and_aliased() {
    let dir = temp_dir(
        "imports",
        &[
            ("lib/consts.mdl", "const g0 = 9.80665 [m/s^2]\n"),
            (
                "lib/aero.mdl",
                "param S = 2 [m^2]\nfn q(rho [kg/m^3], v [m/s]) [Pa] = 0.5 * rho * v^2\n",
            ),
        ],
    );
    let src = "import \"lib/consts.mdl\"\nimport \"lib/aero.mdl\" as aero\n\
               param w = 3 [kg] * g0\nparam lift = aero.q(1.2 [kg/m^3], 10 [m/s]) * 2 [m^2]\n";
    let l = load_in(&dir, src).expect("loads");
    let w = l.model.params.iter().find(|p| p.name == "w").expect("w");
    assert_eq!(w.value, 3.0 * 9.80665);
    // An aliased module's items are only reachable qualified.
    let err = load_in(&dir, "import \"lib/aero.mdl\" as aero\nparam x = S\n")
        .err()
        .expect("fails");
    assert_eq!(err, vec!["E101"]);
}

/// A library's `needs`: checked alone it stands in placeholders for them (every
/// file of models/lib checks alone); imported, the model must define each one
/// with its dimension (E114 at the need, without the E101s that would repeat it).
#[test]
fn a_library_states_what_it_needs() {
    for f in std::fs::read_dir("models/lib").unwrap() {
        let p = f.unwrap().path();
        if let Err(e) = mdl::app::load_file(&p) {
            let codes: Vec<_> = e.diagnostics.iter().map(|d| d.code).collect();
            panic!("{} does not check alone: {codes:?}", p.display());
        }
    }
    let lib = "needs S [m^2], p.v [m/s]\nlet q = S * 2\n\
               graph g in p {\n external air : temperature = 300 [K] + v * 1 [K*s/m]\n}\n";
    let dir = temp_dir("needs", &[("lib/l.mdl", lib)]);
    let phase = |v: &str| {
        format!(
            "phase p {{\n time t [s] initial 0 duration 1\n state x [m] initial 0\n\
             control {v}\n der x = 1 [m/s]\n transcription radau(segments = 2, order = 3)\n}}\n"
        )
    };
    let ok = format!(
        "import \"lib/l.mdl\"\nparam S = 3 [m^2]\n{}",
        phase("v [m/s]")
    );
    load_in(&dir, &ok).expect("the needs are met");
    // S missing: one E114, not also "unknown name `S`".
    let e = load_in(&dir, &format!("import \"lib/l.mdl\"\n{}", phase("v [m/s]")));
    assert_eq!(e.err(), Some(vec!["E114"]));
    // v of the wrong dimension (the library's use of it is then E201 too),
    // and no phase at all.
    let e = load_in(
        &dir,
        &format!(
            "import \"lib/l.mdl\"\nparam S = 3 [m^2]\n{}",
            phase("v [s]")
        ),
    );
    assert_eq!(e.err().map(|c| c[0]), Some("E114"));
    let e = load_in(&dir, "import \"lib/l.mdl\"\nparam S = 3 [m^2]\n");
    assert_eq!(e.err(), Some(vec!["E114"]));
    // Alone, a name the library reads without needing it is still unknown.
    let alone = |text: &str| {
        mdl::app::load_str("l.mdl", text, &dir)
            .map(|_| ())
            .map_err(|f| f.diagnostics.iter().map(|d| d.code).collect::<Vec<_>>())
    };
    assert_eq!(alone(lib), Ok(()));
    assert_eq!(alone("needs S [m^2]\nlet q = S * T\n"), Err(vec!["E101"]));
}

/// A failed declaration still declares its name: uses of it are silent.
#[test]
fn failed_items_do_not_cascade() {
    let err = load_in(
        Path::new("models"),
        "param S = 1 [mps]\nlet y = S * 2\nconst z = y + 1\n",
    )
    .err()
    .expect("fails");
    assert_eq!(err, vec!["E202"]);
}

/// The objective splits into weighted terms (weights folded, dimensions equal).
#[test]
fn objective_terms() {
    let m = load(&format!(
        "{PHASE}design mx [kg] = 1 in [0, 5]\nminimize 2 * final(f.m) + integral(f, u * 1 [kg/m]) - 0.5 * mx\n"
    ));
    let o = m.objective.expect("objective");
    assert_eq!(o.terms.len(), 3);
    assert!(
        matches!(o.terms[0], ObjectiveTerm::Boundary { phase: 0, at: Where::Final, weight, .. } if weight == 2.0)
    );
    assert!(
        matches!(o.terms[1], ObjectiveTerm::Integral { phase: 0, weight, .. } if weight == 1.0)
    );
    assert!(matches!(o.terms[2], ObjectiveTerm::Static { weight, .. } if weight == -0.5));
}

#[test]
fn links_and_settings() {
    let two = format!("{PHASE}{}", PHASE.replace("phase f", "phase g"));
    let m = load(&format!(
        "{two}link f.x = g.x\nsolver {{ tol = 1e-8  max_iter = 300  hessian = exact }}\n"
    ));
    assert_eq!(m.linkages.len(), 1);
    assert_eq!((m.linkages[0].from_phase, m.linkages[0].to_phase), (0, 1));
    let s = &m.solver.entries;
    assert!(matches!(s[0], (ref k, SettingValue::Number(v)) if k == "tol" && v == 1e-8));
    assert!(matches!(s[2], (ref k, SettingValue::Text(ref t)) if k == "hessian" && t == "exact"));
}

/// A link joins the end of one phase to the start of another: the left side's
/// end unless `initial(...)`/`final(...)` say which; the reverse of the
/// declaration order is a warning (W411), two ends of one kind an error.
#[test]
fn links_join_an_end_to_a_start() {
    let two = format!("{PHASE}{}", PHASE.replace("phase f", "phase g"));
    let ends = |link: &str| {
        let l = load_in(Path::new("."), &format!("{two}{link}\n")).expect("loads");
        let k = &l.model.linkages[0];
        let warnings: Vec<_> = l.warnings.iter().map(|d| d.code).collect();
        ((k.from_phase, k.to_phase), warnings)
    };
    assert_eq!(ends("link final(f.x) = initial(g.x)"), ((0, 1), vec![]));
    assert_eq!(ends("link initial(g.x) = final(f.x)"), ((0, 1), vec![]));
    assert_eq!(ends("link g.x = final(f.x)"), ((0, 1), vec![]));
    assert_eq!(ends("link g.x = f.x"), ((1, 0), vec!["W411"]));
    assert_eq!(ends("link final(g.x) = initial(f.x)"), ((1, 0), vec![]));
    let err = load_in(
        Path::new("."),
        &format!("{two}link final(f.x) = final(g.x)\n"),
    );
    assert_eq!(err.err(), Some(vec!["E411"]));
}

#[test]
fn declared_partials() {
    let m = load(
        "param S = 2 [m^2]\nfn drag(rho [kg/m^3], v [m/s], cd) [N] = 0.5 * rho * v^2 * S * cd\n\
                  partial d(drag)/d(v) = rho * v * S * cd\n",
    );
    assert_eq!(m.partials.len(), 1);
    assert_eq!(m.partials[0].input, 1);
    assert_eq!(m.functions[m.partials[0].function].name, "drag");
    // Wrong unit of the declared partial: N/(m/s) expected, N given.
    let err = load_in(
        Path::new("models"),
        "fn f(v [m/s]) [N] = v * 1 [kg/s]\npartial d(f)/d(v) = 1 [N]\n",
    )
    .err();
    assert_eq!(err, Some(vec!["E201"]));
}

/// Boundary constraints and control end values become constraints at the right end.
#[test]
fn phase_constraints() {
    let m = load(&PHASE.replace(
        "transcription",
        "path u * 1 [s/m] <= 0.5\n final x >= 2 [m]\n initial rate(u) = 0 [m/s^2]\n transcription",
    ));
    let c = &m.phases[0].constraints;
    assert_eq!(c.len(), 3);
    assert_eq!(
        (c[0].at, c[0].bounds),
        (
            Where::Path,
            Bounds {
                lower: f64::NEG_INFINITY,
                upper: 0.5
            }
        )
    );
    assert_eq!(
        (c[1].at, c[1].bounds),
        (
            Where::Final,
            Bounds {
                lower: 2.0,
                upper: f64::INFINITY
            }
        )
    );
    assert_eq!((c[2].at, c[2].bounds), (Where::Initial, Bounds::fixed(0.0)));
}

#[test]
fn graph_structure_recorded() {
    let src = format!(
        "{PHASE}component plate(A [m^2], h = 200 [W/(m^2*K)]) {{\n input mdot [kg/s]\n\
         vertex wall : temperature capacitance = 900 [J/K] initial 300 [K]\n vertex fluid : temperature capacitance = 0\n\
         port inlet : temperature\n port outlet : temperature = fluid\n edge conv : wall -> fluid = h * A * (wall - fluid)\n\
         edge adv : inlet -> fluid = mdot * 3500 [J/(kg*K)] * inlet\n}}\n\
         graph thermal in f {{\n a = plate(A = 0.04 [m^2], mdot = 0.1 [kg/s])\n b = plate(A = 0.05 [m^2], mdot = 0.1 [kg/s])\n\
         connect a.outlet -> b.inlet\n external c : temperature = 290 [K]\n connect c -> a.inlet\n}}\n"
    );
    let l = load_in(Path::new("models"), &src).expect("loads");
    assert!(l.warnings.is_empty(), "{:?}", l.warnings);
    let c = &l.model.components[0];
    assert_eq!(c.symbols.len(), 6); // A, h, mdot, wall, fluid, inlet
    assert_eq!((c.vertices.len(), c.ports.len(), c.edges.len()), (2, 2, 2));
    assert_eq!(c.ports[1].vertex, Some(1));
    let g = &l.model.graphs[0];
    assert_eq!(g.instances.len(), 2);
    assert_eq!(
        (g.connections[0].from, g.connections[0].to),
        ((0, 1), (1, 0))
    );
}
