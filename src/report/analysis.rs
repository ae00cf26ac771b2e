//! What a report computes before it draws: the reconstruction with its
//! intervals (and Monte Carlo where asked for), the state at the answer (for
//! the sketch), the χ² profile over θ, and the protocol checks where the case
//! is a protocol.

use crate::case::{Case, CaseError};
use crate::estimation::model::Outcome;
use crate::estimation::outer::Search;
use crate::estimation::problem::Problem;
use crate::estimation::{self, Reconstruction, Settings, Uncertainty};
use crate::protocol::{self, validate};

use super::profile::{self, Profile, ProfileSettings};

/// What to compute.
#[derive(Default)]
pub struct Options<'a> {
    /// The solver settings.
    pub settings: Settings,
    /// The grids of the χ² profile over θ.
    pub profile: ProfileSettings,
    /// Monte Carlo `(samples, seed)`, where asked for.
    pub monte_carlo: Option<(usize, u64)>,
    /// Called once per finished Monte Carlo sample (any thread).
    pub progress: Option<&'a (dyn Fn() + Sync)>,
}

/// A reconstruction with what its report needs besides the result.
#[derive(Debug, Clone)]
pub struct Analysis {
    /// The result, as `precrash reconstruct` computes it with its χ² profiles
    /// (and with `--mc N --seed S` where Monte Carlo was asked for).
    pub result: Reconstruction,
    /// The inverse problem of the case.
    pub problem: Problem,
    /// The outer search at the answer (deterministic: the same search as the
    /// one inside [`estimation::reconstruct_with`]).
    pub search: Search,
    /// The χ² profile over θ, on grids.
    pub profile: Profile,
    /// `precrash validate`'s checks of the case read as a protocol, or why it
    /// is not one.
    pub protocol: Result<validate::Report, String>,
}

impl Analysis {
    /// The model's outcome at the answer: pre- and post-impact motions,
    /// impulses received, collision frame.
    pub fn outcome(&self) -> Outcome {
        let state = self
            .problem
            .state(&self.search.outer, self.search.inner.q.as_slice());
        self.problem.outcome(&state)
    }
}

/// The outlines `validate` can use: a centred `length` × `width` (the
/// sketch's reading, `docs/report.md`), where both are given.
fn outlines(case: &Case) -> validate::Options {
    let mut o = validate::Options::default();
    for (slot, v) in o.outlines.iter_mut().zip(&case.vehicles) {
        if let (Some(l), Some(w)) = (v.length, v.width) {
            *slot = Some(validate::Outline {
                front: 0.5 * l,
                rear: 0.5 * l,
                left: 0.5 * w,
                right: 0.5 * w,
            });
        }
    }
    o
}

/// Reconstructs `case` and computes what its report shows.
pub fn analyse(case: &Case, options: &Options<'_>) -> Result<Analysis, CaseError> {
    let u = Uncertainty {
        profiles: true,
        monte_carlo: options.monte_carlo,
        progress: options.progress,
    };
    let settings = &options.settings;
    // The reconstruction's own problem and optimum: the report goes on from
    // them (no second search).
    let (result, problem, search) = estimation::reconstruct_parts(case, settings, &u)?;
    let profile = profile::theta_profile(&problem, &result, &search, settings, &options.profile);
    let protocol = protocol::from_case(case, case.protocol.restitution)
        .map(|run| validate::validate(&run, &outlines(case)))
        .map_err(|e| e.to_string());
    Ok(Analysis {
        result,
        problem,
        search,
        profile,
        protocol,
    })
}
