//! A model with everything its right-hand side needs, owned in one place:
//! for the tests, benchmarks and studies that drive a model directly (the
//! simulator keeps the same parts, with the forcing in its state).

use crate::fastmath::Simd;
use crate::forcing::{FeedForward, Forcing, Gusts, Pointing, WindClock};
use crate::integrate::{OdeSystem, ShiftedSolve};
use crate::model::Model;
use crate::params::{Controller, Wind};
use crate::rhs::Rhs;
use crate::wind::schedule::GustPieces;
use crate::workspace::Workspace;

/// A model, its forcing, its gusts and its scratch.
#[derive(Debug, Clone)]
pub struct Plant {
    /// The model.
    pub model: Model,
    /// The gusts (calm when turbulence is off).
    pub gusts: Gusts,
    /// The gusts' pieces.
    pub pieces: GustPieces,
    /// Scratch.
    pub ws: Workspace,
    /// Mean wind.
    pub wind: Wind,
    /// Winch controller.
    pub controller: Controller,
    /// Winch payouts [m] at `payout_t_s`.
    pub payout_m: Vec<f64>,
    /// Their rates [m/s] (zero: held).
    pub payout_rate_m_s: Vec<f64>,
    /// Time at which `payout_m` holds [s].
    pub payout_t_s: f64,
    /// The wind's clock.
    pub clock: WindClock,
    /// The pointing inputs (a held zenith pointing on a 500 m hemisphere
    /// unless set: [`crate::lar::build`] sets the parameters').
    pub pointing: Pointing,
    /// Feed-forward lengths (the winches' base lengths, held, unless set).
    pub feed_forward: FeedForward,
    /// Highest instruction-set level of the hot loops.
    pub simd: Simd,
    /// The winch law's jumps still to ramp out (none unless set).
    pub catch_up: crate::forcing::winch::CatchUp,
}

impl Plant {
    /// `model` in calm air with its controller off and no gusts.
    pub fn new(model: Model) -> Self {
        let n_free = model.n_free();
        Self::with_forcing(model, Gusts::calm(n_free), Wind { speed_m_s: 0.0, ..Wind::default() }, Controller { enabled: false, ..Controller::default() })
    }

    /// `model` with `gusts`, `wind` and `controller`; wind not yet on, payouts zero.
    pub fn with_forcing(model: Model, gusts: Gusts, wind: Wind, controller: Controller) -> Self {
        let ws = Workspace::new(&model);
        let payout_m = vec![0.0; model.winches.len()];
        let payout_rate_m_s = payout_m.clone();
        let feed_forward = FeedForward::hold(model.winches.iter().map(|w| w.base_length_m).collect(), [0.0, 0.0]);
        let pointing = Pointing::hold(500.0, 0.0, 0.0);
        Self { model, gusts, pieces: GustPieces::default(), ws, wind, controller, payout_m, payout_rate_m_s, payout_t_s: 0.0, clock: WindClock::default(), pointing, feed_forward, simd: Simd::detect(), catch_up: Default::default() }
    }

    /// The right-hand side with the current forcing.
    pub fn rhs(&mut self) -> Rhs<'_> {
        Rhs {
            model: &self.model,
            forcing: Forcing {
                wind: &self.wind,
                controller: &self.controller,
                payout_m: &self.payout_m,
                payout_rate_m_s: &self.payout_rate_m_s,
                payout_t_s: self.payout_t_s,
                clock: self.clock,
                desired_m: self.pointing.desired_at(self.pointing.t_s).0,
                pointing: &self.pointing,
                feed_forward: &self.feed_forward,
                catch_up: &self.catch_up,
            },
            gusts: &mut self.gusts,
            pieces: &mut self.pieces,
            ws: &mut self.ws,
            simd: self.simd,
        }
    }
}

impl OdeSystem for Plant {
    fn dim(&self) -> usize {
        self.model.dim()
    }
    fn error_len(&self) -> usize {
        self.model.layout.drive_run().start
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        Plant::rhs(self).evaluate(t, y, dy);
    }
    fn prepare_step(&mut self, t: f64, t_want: f64, y: &[f64]) -> f64 {
        Plant::rhs(self).prepare_step(t, t_want, y)
    }
}

impl ShiftedSolve for Plant {
    fn factor_shifted(&mut self, t: f64, y: &[f64], g: f64) -> bool {
        Plant::rhs(self).factor_shifted(t, y, g)
    }
    fn solve_shifted(&mut self, b: &mut [f64]) {
        Plant::rhs(self).solve_shifted(b)
    }
}
