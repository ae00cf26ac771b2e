//! Solver settings with documented defaults.

/// Settings of the inverse. `Settings::default()` documents each default.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Grid points per outer dimension for the deterministic global scan, by
    /// number of outer dimensions: 2 → 13, 3 → 9, 4 → 7 (≈ 2 400 evaluations at most).
    pub grid_points: [usize; 3],
    /// Number of distinct grid cells the local search starts from (default 4).
    pub starts: usize,
    /// Nelder–Mead iterations per outer dimension per run (default 600).
    pub iterations_per_dim: u64,
    /// The same where rest poses are measured (default 60), in the search's
    /// polish and in the refits of profiles and Monte Carlo samples: every
    /// evaluation there simulates the trajectories to rest (about 50 runs),
    /// so a Nelder–Mead run of 600 iterations per dimension took minutes
    /// (`docs/trajectory.md`, "The search with rest poses").
    pub rest_iterations_per_dim: u64,
    /// Where lines of action are fitted, start the outer search from the
    /// minima of its translational twin (the momentum balance) instead of
    /// the grid, the grid only where their answer does not explain the data
    /// (default `true`; `docs/inverse.md`, "Starts from the momentum
    /// balance"). `false` runs the grid, as a check.
    pub physics_starts: bool,
    /// Nelder–Mead iterations per outer dimension of the polish that
    /// certifies a Levenberg–Marquardt answer (default 100). It has to show
    /// that χ² drops by less than `outer::CONVERGED_IMPROVEMENT`; one that
    /// reaches this cap is judged on its improvement scaled by
    /// `iterations_per_dim / polish_iterations_per_dim`, as if it ran the
    /// full budget at the same rate. With the full 600 it crawled along a
    /// flat curved valley: 8 600 evaluations for Δχ² = 4·10⁻⁸ at a held
    /// point of Table 1's speed profile.
    pub polish_iterations_per_dim: u64,
    /// Whether a settled Levenberg–Marquardt answer at a smooth interior
    /// minimum is certified by its Gauss–Newton model instead of the
    /// Nelder–Mead polish (default `true`; `docs/inverse.md`, "Outer
    /// search"). `false` polishes every answer, as a check.
    pub certify_smooth_minima: bool,
    /// Nelder–Mead refinement restarts from the best point (default 2; the
    /// product search polishes its Levenberg–Marquardt answer with one, and
    /// with rest poses only an answer that did not settle).
    pub restarts: usize,
    /// Levenberg–Marquardt iterations per local run (default 50); a run that
    /// reaches it hands over to Nelder–Mead.
    pub lm_iterations: usize,
    /// χ² p-value below which the model is rejected (default 0.001).
    pub reject_p_value: f64,
    /// Smallest ratio of singular values of the column-scaled weighted
    /// Jacobian below which a direction is called undetermined (default 1e-7).
    pub identifiability_ratio: f64,
    /// Gauss–Newton steps of the inner block where its predictions are not
    /// affine (evidence, rest poses; default 40), each a constrained QP
    /// (`docs/inverse.md`, "The inner block with evidence").
    pub inner_steps: usize,
    /// The same while the global scan only ranks its grid (default 6).
    pub screen_inner_steps: usize,
    /// The inner Gauss–Newton stops when a step moves no inner unknown by
    /// more than this, relative to `1 + |q|` (default 1e-13).
    pub inner_step_tolerance: f64,
    /// The same where rest poses are measured (default 1e-9): every step
    /// simulates the trajectories (eight dual runs), and a relative step of
    /// 10⁻⁹ moves χ² by far less than the outer search's own tolerance.
    pub rest_inner_step_tolerance: f64,
    /// Where rest poses are measured and without the energy row, the inner
    /// Gauss–Newton also stops after two consecutive steps that lower χ² by
    /// less than this fraction of `1 + χ²` (default 1e-9): on trajectories
    /// it converges linearly, and the decrease left moves each unknown by
    /// about σ·√Δχ², a few 10⁻⁵ σ. Not elsewhere: the outer search
    /// differentiates the inner optimum, which must be converged to the step
    /// tolerance (the rule there slowed Table 1 1.8×).
    pub inner_stall_decrease: f64,
    /// Cold starts of the inner block from the inverted trajectories that
    /// are run to their minimum, the best by the start QP's χ² (default 3;
    /// `docs/trajectory.md`, "Starts from the inverted trajectories").
    pub rest_starts: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            grid_points: [13, 9, 7],
            starts: 4,
            iterations_per_dim: 600,
            rest_iterations_per_dim: 60,
            physics_starts: true,
            polish_iterations_per_dim: 100,
            certify_smooth_minima: true,
            restarts: 2,
            lm_iterations: 50,
            reject_p_value: 1e-3,
            identifiability_ratio: 1e-7,
            inner_steps: 40,
            screen_inner_steps: 6,
            inner_step_tolerance: 1e-13,
            rest_inner_step_tolerance: 1e-9,
            inner_stall_decrease: 1e-9,
            rest_starts: 3,
        }
    }
}
