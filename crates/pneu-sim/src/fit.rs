//! One parameter an identification may free: a value written to bench paths, with its start
//! and physical bounds. A room below the parts that name their own fit parameters (the valves)
//! and the identification that fits them.

/// One fitted parameter: a value written to one or more bench paths.
#[derive(Debug, Clone, PartialEq)]
pub struct FitParameter {
    /// Its name in reports (the first path).
    pub name: String,
    /// The bench paths that take its value (two for a shared dead volume).
    pub paths: Vec<String>,
    /// The bench's value (SI).
    pub start: f64,
    /// Lower physical bound (SI).
    pub lower: f64,
    /// Upper physical bound (SI).
    pub upper: f64,
}

impl FitParameter {
    /// The parameter at `paths` (named after the first), starting at `start` within
    /// `[lower, upper]`.
    pub fn new(paths: &[&str], start: f64, lower: f64, upper: f64) -> Self {
        FitParameter {
            name: paths.first().map_or_else(String::new, |p| p.to_string()),
            paths: paths.iter().map(|p| p.to_string()).collect(),
            start,
            lower,
            upper,
        }
    }
}
