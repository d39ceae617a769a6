//! The reference prefilter (spec erratum 10): a critically damped second-order
//! filter y_em'' = (y_cmd - y_em)/tau^2 - 2 y_em'/tau, solved in closed form
//! for a held command, so it is exact and stable for any step.

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// y_em, m.
    pub y: f64,
    /// dy_em/dt, m/s.
    pub dy: f64,
}

impl Reference {
    /// d2y_em/dt2 for the command `y_cmd`; with tau = 0 the raw step (0).
    pub fn acceleration(&self, y_cmd: f64, tau: f64) -> f64 {
        if tau > 0.0 {
            (y_cmd - self.y) / (tau * tau) - 2.0 * self.dy / tau
        } else {
            0.0
        }
    }

    /// What the controller sees: (y_em, dy_em, d2y_em); tau = 0 passes the
    /// command through with zero derivatives.
    pub fn output(&self, y_cmd: f64, tau: f64) -> (f64, f64, f64) {
        if tau > 0.0 {
            (self.y, self.dy, self.acceleration(y_cmd, tau))
        } else {
            (y_cmd, 0.0, 0.0)
        }
    }

    /// Advance by h with y_cmd held: e(t) = (c1 + c2 t) exp(-t/tau).
    pub fn advance(&self, y_cmd: f64, tau: f64, h: f64) -> Reference {
        if tau <= 0.0 {
            return Reference { y: y_cmd, dy: 0.0 };
        }
        self.advance_with_decay(y_cmd, tau, h, decay(tau, h))
    }

    /// [`Reference::advance`] with its decay e^(-h/tau) given (`decay(tau, h)`,
    /// which a caller stepping with the same h and tau computes once).
    pub fn advance_with_decay(&self, y_cmd: f64, tau: f64, h: f64, decay: f64) -> Reference {
        if tau <= 0.0 {
            return Reference { y: y_cmd, dy: 0.0 };
        }
        let c1 = self.y - y_cmd;
        let c2 = self.dy + c1 / tau;
        Reference { y: y_cmd + (c1 + c2 * h) * decay, dy: (c2 - (c1 + c2 * h) / tau) * decay }
    }
}

/// The decay e^(-h/tau) of [`Reference::advance`] over a step h (tau > 0).
pub fn decay(tau: f64, h: f64) -> f64 {
    (-h / tau).exp()
}

/// [`decay`] for the last (tau, h) asked, kept: a master's steps repeat them.
#[derive(Debug, Clone, Copy)]
pub struct DecayCache {
    tau: f64,
    h: f64,
    decay: f64,
}

impl Default for DecayCache {
    fn default() -> Self {
        // NaN never matches: the first call computes.
        DecayCache { tau: f64::NAN, h: f64::NAN, decay: f64::NAN }
    }
}

impl DecayCache {
    /// `decay(tau, h)`, bit for bit.
    pub fn get(&mut self, tau: f64, h: f64) -> f64 {
        if tau.to_bits() != self.tau.to_bits() || h.to_bits() != self.h.to_bits() {
            *self = DecayCache { tau, h, decay: decay(tau, h) };
        }
        self.decay
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_response_is_the_critically_damped_formula() {
        // From rest at 0 to 50 m with tau = 5 s: y = 50 (1 - (1 + t/tau) e^(-t/tau)).
        let r = Reference { y: 0.0, dy: 0.0 }.advance(50.0, 5.0, 10.0);
        assert!((r.y - 50.0 * (1.0 - 3.0 * (-2.0f64).exp())).abs() < 1e-12);
        assert!((r.y - 29.7).abs() < 0.05, "the spec's 29.7 m at 10 s");
    }

    #[test]
    fn derivatives_are_consistent() {
        // dy is the time derivative of y and acceleration that of dy.
        let (cmd, tau, h) = (50.0, 5.0, 1e-4);
        let r0 = Reference { y: 3.0, dy: 1.5 };
        let (rm, rp) = (r0.advance(cmd, tau, -h), r0.advance(cmd, tau, h));
        assert!(((rp.y - rm.y) / (2.0 * h) - r0.dy).abs() < 1e-7);
        assert!(((rp.dy - rm.dy) / (2.0 * h) - r0.acceleration(cmd, tau)).abs() < 1e-7);
    }

    #[test]
    fn one_long_step_equals_many_short_ones() {
        let r0 = Reference { y: 0.0, dy: 0.0 };
        let mut r = r0;
        for _ in 0..1000 {
            r = r.advance(50.0, 5.0, 0.01);
        }
        let once = r0.advance(50.0, 5.0, 10.0);
        assert!((r.y - once.y).abs() < 1e-9 && (r.dy - once.dy).abs() < 1e-9);
    }

    #[test]
    fn the_decay_cache_is_the_decay() {
        let mut cache = DecayCache::default();
        for (tau, h) in [(5.0, 0.01), (5.0, 0.01), (0.3, 0.01), (5.0, 0.02), (5.0, 0.01)] {
            assert_eq!(cache.get(tau, h).to_bits(), decay(tau, h).to_bits(), "tau {tau}, h {h}");
        }
        let r = Reference { y: 1.0, dy: -0.5 };
        assert_eq!(r.advance_with_decay(50.0, 5.0, 0.01, cache.get(5.0, 0.01)), r.advance(50.0, 5.0, 0.01));
    }

    #[test]
    fn zero_time_constant_is_the_raw_step() {
        let r = Reference { y: 0.0, dy: 0.0 };
        assert_eq!(r.output(50.0, 0.0), (50.0, 0.0, 0.0));
        assert_eq!(r.advance(50.0, 0.0, 0.01), Reference { y: 50.0, dy: 0.0 });
    }
}
