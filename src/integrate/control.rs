//! The adaptive schemes' one step controller: the step to try, landing on
//! the interval's end, the error norm, the step-size law, the divergence
//! floor and the work counters. The explicit pairs and ROS2 differ only in the law's
//! exponents (and ROS2's lack of memory), given by [`StepLaw`].

/// How the next step follows from an accepted or rejected step's error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepLaw {
    /// h·0.9/√err (a first-order estimate of a second-order step: ROS2).
    Integral,
    /// PI control (Gustafsson) for an estimate of order k − 1:
    /// h·0.9·err^(−0.7/k)·err_prev^(0.4/k), no growth right after a
    /// rejection; a rejected step shrinks by 0.9·err^(−1/k) (RK4(3): k = 4, BS3(2): k = 3).
    Pi {
        /// k.
        k: f64,
    },
}

/// Work counters, cumulative.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepStats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps.
    pub rejected: u64,
    /// Right-hand-side evaluations.
    pub evaluations: u64,
    /// Factorisations of W (linearly implicit schemes only).
    pub factorizations: u64,
}

impl std::ops::Add for StepStats {
    type Output = StepStats;
    fn add(self, o: StepStats) -> StepStats {
        StepStats { steps: self.steps + o.steps, rejected: self.rejected + o.rejected, evaluations: self.evaluations + o.evaluations, factorizations: self.factorizations + o.factorizations }
    }
}

/// A step under the controller's divergence floor: the run has diverged.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UnderFloor;

/// The step controller's settings and memory.
#[derive(Debug, Clone)]
pub struct StepControl {
    /// Absolute error tolerance per step on every state component.
    pub atol: f64,
    /// Largest step [s].
    pub max_step: f64,
    /// Smallest step [s] the caller accepts: a step rejected down to it, or
    /// accepted under it at full length, means the run has diverged (0: only
    /// the relative floor, 1e-10 of the interval).
    pub min_step: f64,
    /// Step the next interval starts with [s].
    pub h: f64,
    /// Error norm of the last accepted step (the PI law's memory).
    pub err_prev: f64,
    /// Work done so far.
    pub stats: StepStats,
    law: StepLaw,
    rejected_last: bool,
    /// This interval has had a full-length step or a rejection.
    full_or_rejected: bool,
}

/// Largest growth of the step meant after a step shortened to land, in an
/// interval of landing steps only (a communication step under the step).
pub const LANDING_GROWTH: f64 = 1.1;

impl StepControl {
    /// A controller of `law` to `atol`, starting at `first_step`, between
    /// `min_step` and `max_step`.
    pub fn new(law: StepLaw, atol: f64, first_step: f64, max_step: f64, min_step: f64) -> Self {
        Self { atol, max_step, min_step, h: first_step.min(max_step), err_prev: 1.0, stats: StepStats::default(), law, rejected_last: false, full_or_rejected: false }
    }

    /// The divergence floor over the interval `t0..t1`.
    #[inline]
    pub fn floor(&self, t0: f64, t1: f64) -> f64 {
        (1e-10 * (t1 - t0).abs().max(1e-3)).max(self.min_step)
    }

    /// Starts an interval (no PI growth limit carried over).
    #[inline]
    pub fn begin(&mut self) {
        self.rejected_last = false;
        self.full_or_rejected = false;
    }

    /// Whether time `t` has not yet reached the interval's end `t1`.
    #[inline]
    pub fn before_end(t: f64, t1: f64) -> bool {
        t1 - t > 1e-12 * t1.abs().max(1.0)
    }

    /// The step meant (`h_try`) and the one to take with `left` to the end
    /// of the interval: the whole rest when it is within 5 % of a step, half
    /// of it when under two steps, so that the interval ends without a sliver.
    #[inline]
    pub fn next_try(&self, left: f64) -> (f64, f64) {
        let h_try = self.h.min(self.max_step);
        let h = if left <= 1.05 * h_try {
            left
        } else if left < 2.0 * h_try {
            0.5 * left
        } else {
            h_try
        };
        (h_try, h)
    }

    /// An accepted step `h` of the `h_try` meant, with error norm `err`:
    /// sets the next step (at most twice `h_try`, at least a fifth of `h`,
    /// never over `max_step`; after a step shortened to land, not under the
    /// `floor` either, so that an importer's sub-microsecond step does not
    /// look like a run-away). Err when a full-length step was under the
    /// floor: the solution runs away faster than any physics here.
    ///
    /// A step shortened to land is also judged as the step meant: its
    /// error scaled by (h_try/h)^k (the estimate's order) gives a proposal
    /// from `h_try`, grown by at most [`LANDING_GROWTH`] and only in an
    /// interval that has had no full-length step nor a rejection (those know
    /// better: the stability limit is not in the error's scaling); the next
    /// step is the larger of that and the landing step's own proposal.
    /// From its own length alone, a landing step capped the growth (the PI
    /// law's bound on small errors gives ~1.8 h): at a 10 ms communication
    /// step RK4(3) settled at two 5 ms steps per interval (h_try 8.98 ms,
    /// under the 9.5 ms that one whole step needs).
    #[inline]
    pub fn accept(&mut self, h: f64, h_try: f64, err: f64, floor: f64) -> Result<(), UnderFloor> {
        self.stats.steps += 1;
        let landed = h < h_try;
        // The memory's power once for both proposals (the same bits).
        let prev_power = match self.law {
            StepLaw::Pi { k } => self.err_prev.powf(0.4 / k),
            StepLaw::Integral => 1.0,
        };
        let factor = |err: f64, rejected_last: bool| match self.law {
            StepLaw::Integral => Self::integral_factor(err),
            StepLaw::Pi { k } => {
                let err = err.max(1e-4);
                (0.9 * err.powf(-0.7 / k) * prev_power).min(if rejected_last { 1.0 } else { 2.0 })
            }
        };
        let next = (h * factor(err, self.rejected_last)).min(2.0 * h_try).max(0.2 * h);
        let next = if landed {
            let meant = err * (h_try / h).powf(self.order());
            let cap = if self.full_or_rejected { 1.0 } else { LANDING_GROWTH };
            next.max(h_try * factor(meant, self.rejected_last).min(cap)).max(floor)
        } else {
            next
        };
        if let StepLaw::Pi { .. } = self.law {
            self.err_prev = err.max(1e-4);
        }
        self.full_or_rejected |= !landed;
        self.rejected_last = false;
        self.h = next.min(self.max_step);
        if h >= h_try && h < floor { Err(UnderFloor) } else { Ok(()) }
    }

    /// A rejected step `h` with error norm `err` (maybe not finite): shrinks
    /// the step; Err when it falls under the `floor`.
    #[inline]
    pub fn reject(&mut self, h: f64, err: f64, floor: f64) -> Result<(), UnderFloor> {
        self.stats.rejected += 1;
        self.rejected_last = true;
        self.full_or_rejected = true;
        let fac = match self.law {
            StepLaw::Integral => Self::integral_factor(err).clamp(0.2, 0.8),
            StepLaw::Pi { k } => (0.9 * err.powf(-1.0 / k)).clamp(0.2, 0.8),
        };
        self.h = h * if err.is_finite() { fac } else { 0.25 };
        if self.h < floor { Err(UnderFloor) } else { Ok(()) }
    }

    /// The power of h the local error estimate goes with.
    #[inline]
    fn order(&self) -> f64 {
        match self.law {
            StepLaw::Integral => 2.0,
            StepLaw::Pi { k } => k,
        }
    }

    #[inline]
    fn integral_factor(err: f64) -> f64 {
        if err > 0.0 { 0.9 / err.sqrt() } else { 4.0 }
    }
}

/// The error norm: the root mean square of `sq(a_j, b_j)` (the scaled
/// squared error of component j from two stage vectors) over every
/// component, in four partial sums so that it vectorises.
#[inline(always)]
pub fn rms_norm(a: &[f64], b: &[f64], sq: impl Fn(f64, f64) -> f64) -> f64 {
    debug_assert_eq!(a.len(), b.len());
    let mut acc = [0.0; 4];
    let (a4, b4) = (a.as_chunks::<4>(), b.as_chunks::<4>());
    for (x, y) in a4.0.iter().zip(b4.0) {
        for j in 0..4 {
            acc[j] += sq(x[j], y[j]);
        }
    }
    for (x, y) in a4.1.iter().zip(b4.1) {
        acc[0] += sq(*x, *y);
    }
    let sum = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    (sum / a.len() as f64).sqrt()
}
