//! The keyword options of `viewplan.plan`, one for each option of `viewplan plan` (same name
//! with `_` for `-`, same default, same meaning), turned into the library's [`PlanOptions`].
//! Starting from the library's defaults and setting the seed where the CLI sets it, a call
//! with no options plans exactly what `viewplan plan` plans.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use viewplan::pipeline::PlanOptions;
use viewplan::reachable::ReachOptions;
use viewplan::refine::Method;

/// Every keyword option, for the error that names an unknown one.
pub const KEYWORDS: &[&str] = &[
    "ipcs",
    "standoff",
    "scale",
    "tolerance",
    "cover_time_limit",
    "coverage_target",
    "weight_a",
    "weight_b",
    "epsilon",
    "bo_iterations",
    "bo_refit_every",
    "ws_count",
    "bc_start_only",
    "aim_rounds",
    "aim_faces",
    "generation_rounds",
    "generation_starts",
    "reachable",
    "reach_round",
    "reach_min_growth",
    "reach_max_samples",
];

/// The refinement method by its CLI name.
pub fn method(name: &str) -> PyResult<Method> {
    [Method::Global, Method::Bc, Method::Ws, Method::Bo]
        .into_iter()
        .find(|m| m.name() == name)
        .ok_or_else(|| PyValueError::new_err(format!("unknown method `{name}`: use global, bc, ws or bo")))
}

/// The mesh options' scale and STEP tolerance among the keywords.
pub struct PartKeywords {
    pub scale: f64,
    /// Metres.
    pub tolerance: f64,
}

/// The pipeline's options and the part's keywords from the method, the seed and the keywords.
pub fn plan_options(
    method: Method,
    seed: u64,
    keywords: Option<&Bound<'_, PyDict>>,
) -> PyResult<(PlanOptions, PartKeywords)> {
    let mut o = PlanOptions {
        seed,
        reachable: Some(ReachOptions {
            seed,
            ..ReachOptions::default()
        }),
        ..PlanOptions::default()
    };
    o.refine.method = method;
    o.refine.seed = seed;
    o.global.seed = seed;
    let mut part = PartKeywords {
        scale: 1.0,
        tolerance: viewplan::mesh::DEFAULT_TOLERANCE_M,
    };
    let Some(keywords) = keywords else {
        return Ok((o, part));
    };
    for (key, value) in keywords.iter() {
        let key: String = key.extract()?;
        match key.as_str() {
            "ipcs" => o.ipcs = count(&key, &value)?,
            "standoff" => o.standoff = optional(&key, &value, number)?,
            "scale" => part.scale = number(&key, &value)?,
            "tolerance" => part.tolerance = number(&key, &value)?,
            "cover_time_limit" => o.cover.time_limit = number(&key, &value)?,
            "coverage_target" => o.cover.coverage_target = optional(&key, &value, number)?,
            "weight_a" => o.refine.weights.a = number(&key, &value)?,
            "weight_b" => o.refine.weights.b = number(&key, &value)?,
            "epsilon" => o.refine.weights.epsilon = number(&key, &value)?,
            "bo_iterations" => o.refine.bo.iterations = count(&key, &value)?,
            "bo_refit_every" => o.refine.bo.refit_every = count(&key, &value)?,
            "ws_count" => o.refine.ws_count = optional(&key, &value, count)?,
            "bc_start_only" => o.refine.probe_bounded_fit = !flag(&key, &value)?,
            "aim_rounds" => o.global.aim.rounds = count(&key, &value)?,
            "aim_faces" => o.global.aim.faces_per_round = count(&key, &value)?,
            "generation_rounds" => o.global.generation.rounds = count(&key, &value)?,
            "generation_starts" => o.global.generation.starts = count(&key, &value)?,
            "reach_round" => reach(&mut o, seed).round = count(&key, &value)?,
            "reach_min_growth" => reach(&mut o, seed).min_growth = number(&key, &value)?,
            "reach_max_samples" => reach(&mut o, seed).max_samples = count(&key, &value)?,
            "reachable" => {}
            _ => {
                return Err(PyValueError::new_err(format!(
                    "unknown option `{key}`: viewplan.plan takes {}",
                    KEYWORDS.join(", ")
                )))
            }
        }
    }
    // Last, so that `reachable=False` wins over the reach_* keywords whatever their order.
    if let Some(v) = keywords.get_item("reachable")? {
        if !flag("reachable", &v)? {
            o.reachable = None;
        }
    }
    Ok((o, part))
}

/// The reachable-surface options, there to be set.
fn reach(o: &mut PlanOptions, seed: u64) -> &mut ReachOptions {
    o.reachable.get_or_insert_with(|| ReachOptions {
        seed,
        ..ReachOptions::default()
    })
}

fn wrong(key: &str, value: &Bound<'_, PyAny>, what: &str) -> PyErr {
    let shown = value.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into());
    PyValueError::new_err(format!("option `{key}` must be {what}, got {shown}"))
}

/// A whole number ≥ 0 (not a bool, though Python's bools are ints).
fn count(key: &str, value: &Bound<'_, PyAny>) -> PyResult<usize> {
    if value.is_instance_of::<pyo3::types::PyBool>() {
        return Err(wrong(key, value, "a whole number ≥ 0"));
    }
    value
        .extract::<usize>()
        .map_err(|_| wrong(key, value, "a whole number ≥ 0"))
}

/// A number (an int is taken as one). Finiteness and range are the library's checks.
fn number(key: &str, value: &Bound<'_, PyAny>) -> PyResult<f64> {
    if value.is_instance_of::<pyo3::types::PyBool>() {
        return Err(wrong(key, value, "a number"));
    }
    value.extract::<f64>().map_err(|_| wrong(key, value, "a number"))
}

fn flag(key: &str, value: &Bound<'_, PyAny>) -> PyResult<bool> {
    value
        .extract::<bool>()
        .map_err(|_| wrong(key, value, "True or False"))
}

/// `None`, or a value that `read` accepts.
fn optional<T>(
    key: &str,
    value: &Bound<'_, PyAny>,
    read: fn(&str, &Bound<'_, PyAny>) -> PyResult<T>,
) -> PyResult<Option<T>> {
    if value.is_none() {
        Ok(None)
    } else {
        read(key, value).map(Some)
    }
}
