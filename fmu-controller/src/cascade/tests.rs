use super::*;
use crate::law::{adaptation_rates_into, euler_step_projected, rates, sat, Rates};
use crate::network::{sigmoid, Network};
use nalgebra::DVector;

const SCALES: [f64; 7] = [10.0, 5.0, 0.5, 0.2, 30.0, 5.0, 1.0];

fn g() -> CascadeGains {
    CascadeGains::default()
}

fn shared() -> Gains {
    crate::default_gains()
}

fn sensors() -> Sensors {
    Sensors { y_e: 12.0, dy_e: 1.5, theta: 0.12, omega_z1: 0.03, v: 29.0 }
}

const REF: ReferenceSignal = ReferenceSignal { y: 10.0, dy: 2.0, ddy: 0.1 };

fn some_weights() -> Adaptive {
    let mut a = Adaptive { network: Network::zeros(3), k_hat: K39_PRIOR, b_hat: [0.01, 0.02, 0.005, 0.001] };
    for (i, w) in a.network.w_ih_t.iter_mut().enumerate() {
        *w = 0.1 * ((i as f64) * 0.7).sin();
    }
    a.network.w_ho = DVector::from_vec(vec![0.5, -0.3, 0.2]);
    a
}

fn evaluate(g: &CascadeGains, s: &Sensors, z: f64, filter: &Reference, a: &Adaptive) -> (CascadeSignals, Evaluation) {
    let mut signals = CascadeSignals::ZERO;
    let mut inner = Evaluation::new(a.network.hidden());
    evaluate_into(g, &shared(), &SCALES, s, None, &REF, z, filter, a, &mut signals, &mut inner);
    (signals, inner)
}

#[test]
fn defaults_are_the_contracts() {
    let g = g();
    assert_eq!((g.k_p, g.k_i, g.tau_f, g.lambda_t, g.big_lambda_t, g.epsilon_t), (0.45, 0.07, 0.1, 3.0, 6.0, 0.005));
    assert_eq!(g.theta_max, 0.3490658503988659);
    assert_eq!((g.gamma_ho_t, g.gamma_ih_t, g.gamma_k_t, g.k39_prior), (20.0, 0.2, 0.5, 0.0126885));
    assert_eq!((g.scale_e_t, g.scale_de_t, g.scale_big_theta, g.scale_ddtheta_d), (0.1, 0.2, 0.2, 1.0));
    assert!(g.validate().is_ok());
}

#[test]
fn outer_loop_is_the_path_angle_pi_clamped() {
    let g = g();
    // Inside the bound: u_o = (dy_em - k_p e - k_i z)/v, z' = e.
    let o = outer_loop(&g, 2.0, 10.0, 3.0, 30.0);
    let u_o = (3.0 - 0.45 * 2.0 - 0.07 * 10.0) / 30.0;
    assert!((o.u_o - u_o).abs() < 1e-16);
    assert_eq!((o.theta_c, o.z_rate), (o.u_o, 2.0));
    // Beyond: clamped to +-theta_max.
    let o = outer_loop(&g, -40.0, 0.0, 0.0, 30.0);
    assert!(o.u_o > g.theta_max);
    assert_eq!(o.theta_c, g.theta_max);
    let o = outer_loop(&g, 40.0, 0.0, 0.0, 30.0);
    assert_eq!(o.theta_c, -g.theta_max);
}

#[test]
fn anti_windup_freezes_z_only_while_the_error_pushes_further_into_the_bound() {
    let g = g();
    // u_o > theta_max: e < 0 would grow u_o further (-k_i z grows): frozen.
    let o = outer_loop(&g, -1.0, -300.0, 0.0, 30.0);
    assert!(o.u_o > g.theta_max);
    assert_eq!(o.z_rate, 0.0);
    // u_o > theta_max with e > 0 unwinds: integrates.
    let o = outer_loop(&g, 1.0, -300.0, 0.0, 30.0);
    assert!(o.u_o > g.theta_max);
    assert_eq!(o.z_rate, 1.0);
    // The mirror image below -theta_max.
    let o = outer_loop(&g, 1.0, 300.0, 0.0, 30.0);
    assert!(o.u_o < -g.theta_max);
    assert_eq!(o.z_rate, 0.0);
    let o = outer_loop(&g, -1.0, 300.0, 0.0, 30.0);
    assert!(o.u_o < -g.theta_max);
    assert_eq!(o.z_rate, -1.0);
    // At the bound exactly nothing is frozen.
    let z_at_bound = -g.theta_max * 30.0 / g.k_i;
    let o = outer_loop(&g, 0.0, z_at_bound, 0.0, 30.0);
    assert!((o.u_o - g.theta_max).abs() < 1e-12);
}

#[test]
fn no_forward_speed_no_path_command() {
    for v in [0.0, -5.0] {
        let o = outer_loop(&g(), -20.0, 4.0, 2.0, v);
        assert_eq!((o.u_o, o.theta_c), (0.0, 0.0));
        assert_eq!(o.z_rate, -20.0, "u_o = 0 is inside the bounds");
        let s = Sensors { v, ..sensors() };
        let (_, inner) = evaluate(&g(), &s, 0.0, &Reference { y: 0.0, dy: 0.0 }, &some_weights());
        assert_eq!((inner.g_factor, inner.delta_command, inner.delta_e), (0.0, 0.0, 0.0));
        assert_eq!(inner.x_a[5], 0.0, "Theta = 0 without speed");
    }
}

#[test]
fn command_filter_closed_form_matches_a_fine_euler_integration() {
    // theta_d'' = (theta_c - theta_d)/tau_f^2 - 2 theta_d'/tau_f, theta_c held.
    let (tau, theta_c) = (0.3, 0.25);
    let start = Reference { y: -0.05, dy: 0.4 };
    let mut closed = start;
    for _ in 0..50 {
        closed = closed.advance(theta_c, tau, 0.02);
    }
    let (mut x, mut dx) = (start.y, start.dy);
    let dt = 1e-6;
    for _ in 0..1_000_000 {
        let ddx = (theta_c - x) / (tau * tau) - 2.0 * dx / tau;
        x += dt * dx;
        dx += dt * ddx;
    }
    assert!((closed.y - x).abs() < 2e-6, "{} vs {x}", closed.y);
    assert!((closed.dy - dx).abs() < 2e-5, "{} vs {dx}", closed.dy);
    // The output's acceleration is that ODE's right-hand side.
    let (y, dy, ddy) = closed.output(theta_c, tau);
    assert_eq!((y, dy), (closed.y, closed.dy));
    assert!((ddy - ((theta_c - y) / (tau * tau) - 2.0 * dy / tau)).abs() < 1e-15);
    // The contract's formula, written out.
    let (c1, c2) = (start.y - theta_c, start.dy + (start.y - theta_c) / tau);
    let h = 0.07;
    let e = (-h / tau).exp();
    let once = start.advance(theta_c, tau, h);
    assert!((once.y - (theta_c + (c1 + c2 * h) * e)).abs() < 1e-16);
    assert!((once.dy - (c2 - (c1 + c2 * h) / tau) * e).abs() < 1e-16);
}

#[test]
fn without_command_filter_theta_d_is_theta_c() {
    let g = CascadeGains { tau_f: 0.0, ..g() };
    let (sig, inner) = evaluate(&g, &sensors(), 3.0, &Reference { y: 0.7, dy: -0.2 }, &some_weights());
    assert_eq!((sig.theta_d, sig.dtheta_d, sig.ddtheta_d), (sig.outer.theta_c, 0.0, 0.0));
    assert_eq!(inner.e, sensors().theta - sig.outer.theta_c);
}

#[test]
fn inner_law_at_one_instant_follows_the_contract() {
    let g = g();
    let s = sensors();
    let a = some_weights();
    let z = 4.0;
    let filter = Reference { y: 0.05, dy: 0.02 };
    let (sig, ev) = evaluate(&g, &s, z, &filter, &a);
    // Outer loop and filter.
    let e = s.y_e - REF.y;
    let u_o = (REF.dy - g.k_p * e - g.k_i * z) / s.v;
    assert!((sig.outer.u_o - u_o).abs() < 1e-15 && sig.outer.theta_c == u_o && sig.e == e);
    let dd = (u_o - 0.05) / (0.1 * 0.1) - 2.0 * 0.02 / 0.1;
    assert!((sig.ddtheta_d - dd).abs() < 1e-14);
    // Inner surface.
    let (e_t, de_t) = (s.theta - 0.05, s.omega_z1 - 0.02);
    let s_t = de_t + 3.0 * e_t;
    assert!((ev.s - s_t).abs() < 1e-15);
    let s_delta = s_t - 0.005 * sat(s_t / 0.005);
    assert!((ev.s_delta - s_delta).abs() < 1e-15);
    // The NN, written out from eq. (3).
    let big_theta = (s.dy_e / s.v).asin();
    let x = [e_t / 0.1, de_t / 0.2, s.theta / 0.5, s.omega_z1 / 0.2, s.v / 30.0, big_theta / 0.2, dd / 1.0, -1.0];
    let mut y_n = 0.0;
    for j in 0..3 {
        let zz: f64 = (0..8).map(|i| a.network.w_ih(j, i) * x[i]).sum();
        y_n += a.network.w_ho[j] * sigmoid(zz);
    }
    for (i, want) in x.iter().enumerate() {
        assert!((ev.x_a[i] - want).abs() < 1e-14, "x_a[{i}]");
    }
    let y_hat = y_n + 6.0 * s_t + 3.0 * de_t - dd;
    assert!((ev.y_hat - y_hat).abs() < 1e-13, "{} vs {y_hat}", ev.y_hat);
    let norm_x = x.iter().map(|v| v * v).sum::<f64>().sqrt();
    let (n_ih, n_ho) = a.network.norms();
    let w = [1.0, norm_x, n_ho * norm_x, n_ih * norm_x];
    let u_c = -sat(s_t / 0.005) * (0..4).map(|i| a.b_hat[i] * w[i]).sum::<f64>();
    assert!((ev.u_c - u_c).abs() < 1e-14);
    let delta = (-y_hat + u_c) / (K39_PRIOR * s.v * s.v);
    assert!((ev.delta_command - delta).abs() < 1e-12);
    assert_eq!(ev.delta_e, delta.clamp(-shared().delta_max, shared().delta_max));
    assert!(ev.delta_e.abs() < shared().delta_max, "the test must not saturate: {}", ev.delta_e);
}

#[test]
fn adaptation_on_the_pitch_channel_uses_the_normalised_k_gain_and_the_applied_deflection() {
    let g = g();
    let a = some_weights();
    // A saturating case: the k law must use the clamped delta_e.
    let s = Sensors { theta: 0.5, ..sensors() };
    let (_, ev) = evaluate(&g, &s, 0.0, &Reference { y: 0.0, dy: 0.0 }, &a);
    assert!(ev.delta_command.abs() > shared().delta_max && ev.s_delta != 0.0);
    let mut r = Rates::zeros(3);
    adaptation_rates_into(&g.adaptation(&shared()), &ev, &a, &mut r);
    let want = 0.5 * K39_PRIOR * K39_PRIOR * ev.s_delta * s.v * s.v * ev.delta_e;
    assert!((r.k_hat - want).abs() < 1e-15 * want.abs().max(1.0), "{} vs {want}", r.k_hat);
    let f = &ev.forward;
    for j in 0..3 {
        let w_ho = 20.0 * (f.s[j] - f.s_prime[j] * f.z[j]) * ev.s_delta;
        assert!((r.w_ho[j] - w_ho).abs() < 1e-12);
        for i in 0..8 {
            let w_ih = 0.2 * ev.x_a[i] * ev.s_delta * a.network.w_ho[j] * f.s_prime[j];
            assert!((r.w_ih(j, i, &a.network) - w_ih).abs() < 1e-12);
        }
    }
    for i in 0..4 {
        assert!((r.b_hat[i] - 0.01 * ev.s_delta.abs() * ev.w[i]).abs() < 1e-15);
    }
    // The depth law's gains give other rates: the cascade's are its own.
    assert_ne!(rates(&shared(), &ev, &a).w_ho[0], r.w_ho[0]);
}

#[test]
fn k_hat_t_stays_in_half_to_twice_the_prior_either_sign() {
    for prior in [K39_PRIOR, -K39_PRIOR] {
        let g = CascadeGains { k39_prior: prior, ..g() };
        let (lo, hi) = g.k_bounds();
        assert_eq!((lo, hi), if prior > 0.0 { (0.5 * prior, 2.0 * prior) } else { (2.0 * prior, 0.5 * prior) });
        let mut a = some_weights();
        a.k_hat = prior;
        let mut r = Rates::zeros(3);
        for (push, bound) in [(1e6, hi), (-1e6, lo)] {
            r.k_hat = push;
            euler_step_projected(&mut a, &r, 0.01, lo, hi);
            assert_eq!(a.k_hat, bound);
        }
    }
}

#[test]
fn validation_checks_the_rule_no_range_expresses() {
    // (Each parameter's own range is in the variable table: tested with it.)
    let mut c = g();
    c.k39_prior = 0.0;
    assert!(c.validate().unwrap_err().contains("k39_prior = 0.0 rejected"));
    let edges = CascadeGains { tau_f: 0.0, k_p: 0.0, k_i: 0.0, gamma_ho_t: 0.0, k39_prior: -1e-9, ..g() };
    assert!(edges.validate().is_ok());
}
