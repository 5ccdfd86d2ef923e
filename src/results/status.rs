//! The text of a solver status in result files and summaries: the variant's
//! name, the same text serde writes into `solution.json`.

use crate::solve::Status;
use std::fmt;

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{self:?}")
    }
}

#[cfg(test)]
mod tests {
    use crate::solve::Status;

    /// `solution.json` files written before the status was typed hold these
    /// strings; they must read back, and a status must write the same text.
    #[test]
    fn statuses_read_and_write_as_their_names() {
        for (s, name) in [
            (Status::Solved, "Solved"),
            (Status::SolvedToAcceptableLevel, "SolvedToAcceptableLevel"),
            (Status::MaxIterations, "MaxIterations"),
            (Status::MaxTime, "MaxTime"),
            (Status::DivergingIterates, "DivergingIterates"),
            (Status::Infeasible, "Infeasible"),
            (Status::LineSearchFailed, "LineSearchFailed"),
            (Status::EvaluationError, "EvaluationError"),
            (Status::NumericalError, "NumericalError"),
            (Status::InvalidProblem, "InvalidProblem"),
        ] {
            let json = format!("\"{name}\"");
            assert_eq!(serde_json::to_string(&s).expect("serialises"), json);
            assert_eq!(serde_json::from_str::<Status>(&json).expect("reads"), s);
            assert_eq!(s.to_string(), name);
        }
    }
}
