//! A compressed-sparse-column matrix: the form of the QP's `P` and `A` that
//! every QP method reads (Clarabel's own type is made from it at its
//! boundary, `clarabel_qp.rs`).

/// An `m × n` CSC matrix: column `j` holds the entries
/// `colptr[j]..colptr[j + 1]` of `rowval` (row indices, increasing) and
/// `nzval` (values).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Csc {
    pub m: usize,
    pub n: usize,
    pub colptr: Vec<usize>,
    pub rowval: Vec<usize>,
    pub nzval: Vec<f64>,
}

impl Csc {
    pub fn new(m: usize, n: usize, colptr: Vec<usize>, rowval: Vec<usize>, nzval: Vec<f64>) -> Csc {
        debug_assert_eq!(colptr.len(), n + 1);
        debug_assert_eq!(rowval.len(), nzval.len());
        Csc {
            m,
            n,
            colptr,
            rowval,
            nzval,
        }
    }
}
