//! How the library's errors reach Python: as `ValueError` (bad input) or `OSError` (output
//! that cannot be written), with the message the CLI prints after `error: `. The CLI names an
//! invalid option by its flag; Python names it by its keyword.

use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::PyErr;
use viewplan::error::Error;

/// The keyword of `viewplan.plan` that sets each option the library names in its errors (the
/// twin of the CLI's flag table).
const KEYWORDS: &[(&str, &str)] = &[
    ("number of candidates (IPCs)", "ipcs"),
    ("standoff", "standoff"),
    ("objective weight a", "weight_a"),
    ("objective weight b", "weight_b"),
    ("objective epsilon", "epsilon"),
    ("workspace samples", "ws_count"),
    ("GP refit interval", "bo_refit_every"),
    ("set-cover time limit", "cover_time_limit"),
    ("coverage target", "coverage_target"),
    ("reachable-surface sampling", "reach_round / reach_max_samples"),
    ("reachable-surface growth threshold", "reach_min_growth"),
    ("adaptive candidates", "aim_faces"),
    ("column generation", "generation_starts"),
];

/// The message of any error, as the CLI prints it: the error and its causes, `: `-separated.
pub fn message<E>(e: E) -> String
where
    E: std::error::Error + Send + Sync + 'static,
{
    format!("{:#}", anyhow::Error::from(e))
}

/// A library error as a Python exception.
pub fn to_py(e: Error) -> PyErr {
    match e {
        Error::InvalidOption { option, problem } => {
            let name = KEYWORDS
                .iter()
                .find(|(o, _)| *o == option)
                .map_or(option, |(_, k)| k);
            PyValueError::new_err(format!("{name} ({option}): {problem}"))
        }
        Error::Output { .. } => PyOSError::new_err(message(e)),
        e => PyValueError::new_err(message(e)),
    }
}

/// Any error of an input stage (mesh, sensor, cell, pose) as a `ValueError`.
pub fn input<E>(e: E) -> PyErr
where
    E: std::error::Error + Send + Sync + 'static,
{
    PyValueError::new_err(message(e))
}
