//! `viewplan._viewplan`: the Python module behind the `viewplan` package. It is as thin as the
//! CLI: it turns Python arguments into the library's types, calls the library and hands the
//! results back as numpy arrays. Every check of a value is the library's, so Python reads the
//! CLI's error messages (as `ValueError`).
//!
//! One file per concept: where the part comes from (`part`), the keyword options
//! (`options`), the plan (`plan`), the visibility matrix (`visibility`) and how errors
//! reach Python (`errors`).

mod errors;
mod options;
mod part;
mod plan;
mod visibility;

use pyo3::prelude::*;

#[pymodule]
fn _viewplan(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("EXAMPLES", viewplan::parts::EXAMPLES.to_vec())?;
    m.add("OPTIONS", options::KEYWORDS.to_vec())?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_function(wrap_pyfunction!(visibility::visibility, m)?)?;
    m.add_function(wrap_pyfunction!(part::example, m)?)?;
    m.add_class::<plan::Plan>()?;
    Ok(())
}
