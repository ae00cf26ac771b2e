//! The solver's internals, for precrash's own tests and benches only: not
//! part of the public API and without any stability promise (hidden from the
//! documentation). The library's front is [`crate::case`],
//! [`crate::estimation::reconstruct`] and its [`crate::estimation::Settings`]
//! and [`crate::estimation::Reconstruction`], [`crate::forward`],
//! [`crate::protocol`] and [`crate::report`].

/// The final audit of an answer's constraints.
pub mod audit {
    pub use crate::estimation::audit::*;
}

/// The inner convex block (bounded QP, active set, clarabel).
pub mod inner {
    pub use crate::estimation::inner::*;
}

/// The forward models behind one interface.
pub mod model {
    pub use crate::estimation::model::*;
}

/// Closed forms of the momentum balance (starts of the search).
pub mod momentum {
    pub use crate::estimation::momentum::*;
}

/// Monte Carlo refits.
pub mod montecarlo {
    pub use crate::estimation::montecarlo::*;
}

/// The outer search.
pub mod outer {
    pub use crate::estimation::outer::*;
}

/// The inverse problem assembled from a case.
pub mod problem {
    pub use crate::estimation::problem::*;
}

/// χ² profiles.
pub mod profile {
    pub use crate::estimation::profile::*;
}
