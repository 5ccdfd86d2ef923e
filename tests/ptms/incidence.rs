//! Incidence matrices, builder validation, assembly and drawings of small PTMS graphs.
//! References: matrices written by hand from the paper's definition (eq. 27: +1 tail,
//! −1 head; eq. 29: sources +1, sinks −1), exact; the assembled net power against
//! `−M̄ P + D Pᵉ` computed with nalgebra from those hand matrices (1e-12 relative).

use mdl::ad::compile_exprs;
use mdl::ir::{ExprArena, VarRef};
use mdl::ptms::dot::{layer_columns, to_dot, to_svg};
use mdl::ptms::{assemble, Domain, GraphError, GraphWarning, PtmsGraph, VertexKind};
use nalgebra::{DMatrix, DVector};

/// a (dynamic) → b (algebraic) → c (dynamic) → amb (external) → a; heater at a, loss at c.
/// Every flow and external power is its own leaf (`Control(j)`) so the matrices can be read
/// back from the assembled expressions.
fn small_graph(ar: &mut ExprArena) -> PtmsGraph {
    let mut g = PtmsGraph::new();
    let (xa, xb, xc) = (
        ar.var(VarRef::State(0)),
        ar.var(VarRef::Algebraic(0)),
        ar.var(VarRef::State(1)),
    );
    let (ca, cc, zero) = (ar.constant(10.0), ar.constant(20.0), ar.constant(0.0));
    g.add_vertex(ar, "a", Domain::Temperature, ca, xa).unwrap();
    g.add_vertex(ar, "b", Domain::Temperature, zero, xb)
        .unwrap();
    g.add_vertex(ar, "c", Domain::Temperature, cc, xc).unwrap();
    let amb = ar.constant(300.0);
    g.add_external(ar, "amb", Domain::Temperature, amb).unwrap();
    let p: Vec<_> = (0..6).map(|j| ar.var(VarRef::Control(j))).collect();
    g.add_edge("e1", "a", "b", p[0]).unwrap();
    g.add_edge("e2", "b", "c", p[1]).unwrap();
    g.add_edge("e3", "c", "amb", p[2]).unwrap();
    g.add_edge("e4", "amb", "a", p[3]).unwrap();
    g.add_source("heater", "a", p[4]).unwrap();
    g.add_sink("loss", "c", p[5]).unwrap();
    g
}

#[test]
fn m_bar_and_d_match_hand_matrices() {
    let mut ar = ExprArena::new();
    let g = small_graph(&mut ar);
    let asm = assemble(&g, &mut ar);
    let inc = &asm.incidence;
    #[rustfmt::skip]
    let m_bar = DMatrix::from_row_slice(3, 4, &[
         1.0,  0.0,  0.0, -1.0,
        -1.0,  1.0,  0.0,  0.0,
         0.0, -1.0,  1.0,  0.0,
    ]);
    let m_ext = DMatrix::from_row_slice(1, 4, &[0.0, 0.0, -1.0, 1.0]);
    #[rustfmt::skip]
    let d = DMatrix::from_row_slice(3, 2, &[
        1.0,  0.0,
        0.0,  0.0,
        0.0, -1.0,
    ]);
    assert_eq!(inc.m_bar.dense, m_bar);
    assert_eq!(inc.m_ext.dense, m_ext);
    assert_eq!(inc.d.dense, d);
    assert_eq!(inc.m_bar.rows, ["a", "b", "c"]);
    assert_eq!(inc.m_bar.cols, ["e1", "e2", "e3", "e4"]);
    assert_eq!(inc.d.cols, ["heater", "loss"]);
    // Every column of the full M sums to zero (one tail, one head).
    for j in 0..4 {
        assert_eq!(inc.m.dense.column(j).sum(), 0.0);
    }
    assert_eq!(inc.m.nnz(), 8);
    assert_eq!(inc.d.triplets(), vec![(0, 0, 1.0), (2, 1, -1.0)]);
    // Kinds from the capacitances.
    assert_eq!(g.vertices[0].kind, VertexKind::Dynamic);
    assert_eq!(g.vertices[1].kind, VertexKind::Algebraic);
    assert!(g.vertices[3].is_external());

    // Assembled net power = −M̄ P + D Pᵉ at a random point; rates divide by C.
    let mut outs: Vec<_> = asm.net_power.iter().map(|(_, e)| *e).collect();
    outs.extend(asm.rates.iter().map(|(_, e)| *e));
    outs.push(asm.residuals[0].1);
    let inputs: Vec<VarRef> = (0..6).map(VarRef::Control).collect();
    let tape = compile_exprs(&ar, &[], &outs, Some(&inputs)).unwrap();
    let x = [3.7, -1.2, 8.25, 0.6, 12.0, 2.5];
    let y = tape.compiled.value(&x);
    let p = DVector::from_row_slice(&x[0..4]);
    let pe = DVector::from_row_slice(&x[4..6]);
    let want = -&m_bar * p + &d * pe;
    for i in 0..3 {
        assert!((y[i] - want[i]).abs() <= 1e-12 * want[i].abs().max(1.0));
    }
    assert!((y[3] - want[0] / 10.0).abs() < 1e-12, "rate of a");
    assert!((y[4] - want[2] / 20.0).abs() < 1e-12, "rate of c");
    assert!((y[5] - want[1]).abs() < 1e-12, "residual of b");

    // Text form names rows and columns.
    let text = format!("{inc}");
    assert!(text.contains("e4") && text.contains("heater") && text.contains("amb"));
    let line_b = text.lines().find(|l| l.starts_with("b ")).unwrap();
    assert_eq!(
        line_b.split_whitespace().collect::<Vec<_>>(),
        ["b", "-1", "+1", ".", "."]
    );
}

#[test]
fn builder_rejects_bad_graphs_with_named_errors() {
    let mut ar = ExprArena::new();
    let mut g = PtmsGraph::new();
    let x = ar.var(VarRef::State(0));
    let y = ar.var(VarRef::State(1));
    let c = ar.constant(1.0);
    let f = ar.constant(2.0);
    g.add_vertex(&ar, "wall", Domain::Temperature, c, x)
        .unwrap();
    g.add_vertex(&ar, "fluid", Domain::Temperature, c, y)
        .unwrap();
    g.add_external(&mut ar, "air", Domain::Temperature, f)
        .unwrap();
    g.add_external(&mut ar, "sky", Domain::Temperature, f)
        .unwrap();

    let e = g.add_edge("q", "wall", "flud", f).unwrap_err();
    assert_eq!(
        e,
        GraphError::UnknownVertex {
            what: "edge",
            item: "q".into(),
            vertex: "flud".into()
        }
    );
    assert!(e.to_string().contains("`flud`") && e.to_string().contains("edge `q`"));
    let e = g
        .add_vertex(&ar, "wall", Domain::Temperature, c, x)
        .unwrap_err();
    assert_eq!(
        e,
        GraphError::Duplicate {
            name: "wall".into()
        }
    );
    let e = g.add_edge("loop", "wall", "wall", f).unwrap_err();
    assert!(matches!(e, GraphError::SelfLoop { .. }), "{e}");
    let e = g.add_edge("rad", "air", "sky", f).unwrap_err();
    assert!(matches!(e, GraphError::ExternalToExternal { .. }), "{e}");
    let e = g.add_source("sun", "air", f).unwrap_err();
    assert!(
        matches!(e, GraphError::OnExternal { what: "source", .. }),
        "{e}"
    );
    let e = g.add_sink("drain", "nowhere", f).unwrap_err();
    assert!(e.to_string().contains("sink `drain`") && e.to_string().contains("`nowhere`"));
    g.add_edge("q", "wall", "fluid", f).unwrap();
    // An edge name is taken too.
    let e = g.add_source("q", "wall", f).unwrap_err();
    assert_eq!(e, GraphError::Duplicate { name: "q".into() });
    assert_eq!(g.edges.len(), 1, "failed calls add nothing");
    // `air` and `sky` are touched by nothing.
    assert_eq!(
        g.warnings(),
        vec![
            GraphWarning::Isolated {
                vertex: "air".into()
            },
            GraphWarning::Isolated {
                vertex: "sky".into()
            }
        ]
    );
    assert_eq!(
        Domain::from_keyword("angular_velocity"),
        Some(Domain::AngularVelocity)
    );
    assert_eq!(Domain::MassFlow.unit(), "kg/s");
    assert_eq!(Domain::from_keyword("velocity"), None);
}

#[test]
fn drawings_show_every_vertex_and_edge() {
    let mut ar = ExprArena::new();
    let g = small_graph(&mut ar);
    let dot = to_dot(&g, "small");
    assert!(dot.starts_with("digraph \"small\" {"));
    for e in [
        "\"a\" -> \"b\"",
        "\"b\" -> \"c\"",
        "\"c\" -> \"amb\"",
        "\"amb\" -> \"a\"",
    ] {
        assert!(dot.contains(e), "missing {e}");
    }
    assert!(dot.contains("filled,dashed"), "external vertex dashed");
    assert!(dot.contains("#d62728"), "temperature is red");
    let svg = to_svg(&g, "small <graph>");
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert_eq!(svg.matches("<ellipse").count(), 4);
    // Edges, the source and the sink are arrows.
    assert_eq!(svg.matches("marker-end").count(), 4 + 2);
    assert_eq!(svg.matches("stroke-dasharray").count(), 1);
    assert!(svg.contains("small &lt;graph&gt;"), "title escaped");
    // The graph is one cycle through amb; a, b, c follow it (amb has an in-edge too, so the
    // layering starts from the first vertex).
    assert_eq!(layer_columns(&g), vec![0, 1, 2, 3]);
}
