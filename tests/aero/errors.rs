//! Bad input to the planform, mesh and lattice gives an `AeroError` naming the problem,
//! never a panic or a NaN.

use mdl::aero::*;

fn cp() -> Vec<f64> {
    explorer_baseline_chord().unwrap()
}

#[test]
fn negative_chord_from_a_control_point() {
    let mut c = cp();
    c[4] = -0.4; // the tip chord goes negative
    let pf = Planform::<f64>::explorer(c, vec![0.0; 5]).unwrap();
    let err = pf.mesh(20, 2, Spacing::SineTip).unwrap_err();
    match &err {
        AeroError::NonPositiveChord { station, y, value } => {
            assert!(*value <= 0.0 && *y > 0.0 && *station > 0);
        }
        e => panic!("unexpected {e:?}"),
    }
    let msg = err.to_string();
    println!("{msg}");
    assert!(msg.contains("station") && msg.contains("chord"));
}

#[test]
fn zero_and_negative_span() {
    for b in [0.0, -3.0, f64::NAN] {
        let r = Planform::<f64>::new(b, cp(), vec![0.0; 5], explorer_basis().unwrap(), 0.0, 0.0);
        assert!(matches!(r, Err(AeroError::NonPositiveSpan { .. })), "{r:?}");
    }
}

#[test]
fn zero_panels() {
    let pf = Planform::<f64>::explorer(cp(), vec![0.0; 5]).unwrap();
    assert!(matches!(
        pf.mesh(0, 2, Spacing::SineTip),
        Err(AeroError::NoPanels {
            direction: "spanwise",
            ..
        })
    ));
    assert!(matches!(
        pf.mesh(20, 0, Spacing::SineTip),
        Err(AeroError::NoPanels {
            direction: "chordwise",
            ..
        })
    ));
}

#[test]
fn wrong_length_control_points() {
    let r = Planform::<f64>::explorer(vec![1.0; 4], vec![0.0; 5]);
    assert!(
        matches!(
            r,
            Err(AeroError::ControlPointCount {
                expected: 5,
                got: 4,
                ..
            })
        ),
        "{r:?}"
    );
    let r = Planform::<f64>::explorer(cp(), vec![0.0; 6]);
    assert!(
        matches!(
            r,
            Err(AeroError::ControlPointCount {
                expected: 5,
                got: 6,
                ..
            })
        ),
        "{r:?}"
    );
    println!("{}", r.unwrap_err());
}

#[test]
fn bad_sections_and_angle() {
    let s = Sections {
        y: vec![0.0, 1.0, 1.0],
        x_le: vec![0.0; 3],
        chord: vec![1.0; 3],
        twist: vec![0.0; 3],
    };
    assert!(matches!(
        Mesh::from_sections(&s, 1),
        Err(AeroError::BadStations { station: 2, .. })
    ));
    let s = Sections {
        y: vec![0.0, 1.0],
        x_le: vec![0.0; 2],
        chord: vec![1.0, f64::INFINITY],
        twist: vec![0.0; 2],
    };
    assert!(matches!(
        Mesh::from_sections(&s, 1),
        Err(AeroError::NonFinite { .. })
    ));
    let s = Sections {
        y: vec![0.0, 1.0],
        x_le: vec![0.0; 3],
        chord: vec![1.0; 2],
        twist: vec![0.0; 2],
    };
    assert!(matches!(
        Mesh::from_sections(&s, 1),
        Err(AeroError::Dimension(_))
    ));
    let pf = Planform::<f64>::explorer(cp(), vec![0.0; 5]).unwrap();
    let vlm = Vlm::new(pf.mesh(4, 1, Spacing::Uniform).unwrap()).unwrap();
    assert!(matches!(
        vlm.analyse(f64::NAN),
        Err(AeroError::NonFinite { .. })
    ));
}

#[test]
fn singular_system_is_an_error() {
    let a = vec![1.0, 2.0, 2.0, 4.0];
    assert!(matches!(
        solve_dual(&a, &[1.0, 2.0]),
        Err(AeroError::SingularMatrix { .. })
    ));
    assert!(matches!(
        solve_dual(&a, &[1.0]),
        Err(AeroError::Dimension(_))
    ));
}
