//! Progress of the long stages, reported to whoever runs the pipeline: the CLI draws bars, a
//! library caller may ignore it ([`Quiet`]). The library itself prints nothing.

/// Receives progress of the long stages.
pub trait Progress: Sync {
    /// A stage starts with `total` steps.
    fn start(&self, _stage: &str, _total: u64) {}
    /// One step of the current stage is done.
    fn step(&self) {}
    /// The current stage is done.
    fn finish(&self) {}
}

/// No progress output.
pub struct Quiet;
impl Progress for Quiet {}
