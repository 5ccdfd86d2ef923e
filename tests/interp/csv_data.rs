//! CSV loading: the two data files of the project, and each error with its line/column.

use mdl::interp::{
    read_columns, read_grid, Extrapolation, Method1, Method2, Table1D, Table2D, TableError,
};

const US1976: &str = include_str!("../../models/data/us1976_atmosphere.csv");
const J79: &str = include_str!("../../models/data/j79_max_thrust.csv");

/// The US 1976 file: 194 data rows from -4572 m to 76200 m (every 304.8 m, every 3048 m
/// above 51816 m); first, sea-level and last values
/// as printed in the file (exact parse).
#[test]
fn reads_us1976_columns() {
    let (h, t) = read_columns(US1976, "h_m", "T_K").unwrap();
    assert_eq!(h.len(), 194);
    assert_eq!((h[193], t[193]), (76200.0, 204.25));
    assert_eq!((h[0], t[0]), (-4572.0, 317.8677778));
    assert_eq!((h[15], t[15]), (0.0, 288.15));
    let (_, p) = read_columns(US1976, "h_m", "p_Pa").unwrap();
    assert_eq!(p[15], 101324.6637);
    Table1D::new(h, t, Method1::Akima, Extrapolation::Extrapolate).unwrap();
}

/// The J79 thrust grid: 10 altitudes x 10 Mach numbers; corner values as printed in the
/// file; builds a bicubic table that returns them (tolerance 1e-9 relative).
#[test]
fn reads_j79_grid() {
    let (h, m, z) = read_grid(J79).unwrap();
    assert_eq!(
        h,
        [0.0, 1524.0, 3048.0, 4572.0, 6096.0, 7620.0, 9144.0, 12192.0, 15240.0, 21336.0]
    );
    assert_eq!(m, [0.0, 0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 1.8]);
    assert_eq!(z.len(), 100);
    assert_eq!(z[0], 134380.7745);
    assert_eq!(z[9], 142420.2412);
    assert_eq!(z[99], 11036.58489);
    let t = Table2D::new(h, m, z, Method2::Bicubic, Extrapolation::Extrapolate).unwrap();
    let v = t.eval(12192.0_f64, 0.8);
    assert!((v - 41686.64836).abs() < 1e-9 * 41686.64836, "{v}");
}

/// Comments, blank lines, spaces and quotes are accepted; the header may have any order.
#[test]
fn accepts_comments_blanks_and_quotes() {
    let text = "# comment\n\n\"y\", x ,other\n  # indented comment\n2, 0, a\n\n3,1.5,b\r\n";
    let (x, y) = read_columns(text, "x", "y").unwrap();
    assert_eq!((x, y), (vec![0.0, 1.5], vec![2.0, 3.0]));
    let (r, c, z) = read_grid("h,0.5,M1\n0,1,2\n10,3,4\n").unwrap();
    assert_eq!(
        (r, c, z),
        (vec![0.0, 10.0], vec![0.5, 1.0], vec![1.0, 2.0, 3.0, 4.0])
    );
}

/// Each error names the line (1-based, counting comments and blank lines) and column.
#[test]
fn errors_carry_line_and_column() {
    let e = read_columns("# c\nx,y\n0,1\n1,2,3\n", "x", "y").unwrap_err();
    assert_eq!(
        e,
        TableError::RaggedRow {
            line: 4,
            found: 3,
            expected: 2
        }
    );
    assert_eq!(e.to_string(), "line 4: row has 3 cells, the header has 2");

    let e = read_columns("x,y\n0,1\n\n1,abc\n", "x", "y").unwrap_err();
    assert_eq!(
        e,
        TableError::BadNumber {
            line: 4,
            column: 2,
            text: "abc".into()
        }
    );
    assert_eq!(e.to_string(), "line 4, column 2: `abc` is not a number");

    let e = read_columns("x,y\n0,1\n", "x", "z").unwrap_err();
    assert_eq!(e.to_string(), "no column named `z`; the header has: x, y");
    assert!(matches!(e, TableError::UnknownColumn { .. }));

    let e = read_columns("x,y\n0,1\n2,1\n2,5\n", "x", "y").unwrap_err();
    assert!(
        matches!(
            e,
            TableError::NotIncreasing {
                index: 2,
                line: Some(4),
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(
        e.to_string(),
        "axis x is not strictly increasing: x[2] = 2 does not exceed x[1] = 2 (line 4)"
    );

    let e = read_columns("x,y\n0,inf\n", "x", "y").unwrap_err();
    assert!(
        matches!(e, TableError::NonFinite { line: Some(2), .. }),
        "{e:?}"
    );

    assert_eq!(
        read_columns("# only comments\n\n", "x", "y").unwrap_err(),
        TableError::Empty("header row")
    );
    assert_eq!(
        read_columns("x,y\n", "x", "y").unwrap_err(),
        TableError::Empty("data rows")
    );
    assert!(matches!(
        read_columns("x,x\n1,2\n", "x", "x").unwrap_err(),
        TableError::DuplicateColumn { line: 1, .. }
    ));

    // Grid: header cell without a number, decreasing header axis, ragged and bad cells.
    let e = read_grid("h,M0,Mach\n0,1,2\n").unwrap_err();
    assert_eq!(
        e,
        TableError::BadNumber {
            line: 1,
            column: 3,
            text: "Mach".into()
        }
    );
    let e = read_grid("h,M1,M0.5\n0,1,2\n").unwrap_err();
    assert!(
        matches!(
            e,
            TableError::NotIncreasing {
                index: 1,
                line: Some(1),
                ..
            }
        ),
        "{e:?}"
    );
    let e = read_grid("h,M0,M1\n0,1,2\n#\n1,2\n").unwrap_err();
    assert_eq!(
        e,
        TableError::RaggedRow {
            line: 4,
            found: 2,
            expected: 3
        }
    );
    let e = read_grid("h,M0,M1\n0,1,2\n1,2,x2\n").unwrap_err();
    assert_eq!(
        e,
        TableError::BadNumber {
            line: 3,
            column: 3,
            text: "x2".into()
        }
    );
    let e = read_grid("h,M0,M1\n5,1,2\n1,2,3\n").unwrap_err();
    assert!(matches!(e, TableError::NotIncreasing { line: Some(3), .. }));
    assert!(matches!(
        read_grid("h\n0\n").unwrap_err(),
        TableError::Empty(_)
    ));
    assert_eq!(
        read_grid("h,M0\n").unwrap_err(),
        TableError::Empty("data rows")
    );
}
