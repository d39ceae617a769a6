use super::*;
use crate::reference::Reference;

const K29: f64 = crate::K29_NOMINAL;
const SCALES: [f64; 7] = [10.0, 5.0, 0.5, 0.2, 30.0, 5.0, 1.0];

fn gains() -> Gains {
    crate::default_gains()
}

fn level(y_e: f64, dy_e: f64) -> Sensors {
    Sensors { y_e, dy_e, theta: 0.05, omega_z1: 0.01, v: 30.0 }
}

fn adaptive(hidden: usize) -> Adaptive {
    Adaptive { network: Network::zeros(hidden), k_hat: K29, b_hat: [0.0; 4] }
}

fn some_weights() -> Adaptive {
    let mut a = adaptive(3);
    for (i, w) in a.network.w_ih_t.iter_mut().enumerate() {
        *w = 0.1 * ((i as f64) * 0.7).sin();
    }
    a.network.w_ho = DVector::from_vec(vec![0.5, -0.3, 0.2]);
    a.b_hat = [0.1, 0.2, 0.05, 0.01];
    a
}

const REF: ReferenceSignal = ReferenceSignal { y: 10.0, dy: 2.0, ddy: 0.1 };

#[test]
fn error_sign_and_sliding_surface() {
    // Deeper than the reference: e > 0 (erratum 1), S = de + lambda e (erratum 2).
    let ev = evaluate(&gains(), &SCALES, &level(12.0, 3.0), &REF, &adaptive(10));
    assert_eq!(ev.e, 2.0);
    assert_eq!(ev.de, 1.0);
    assert_eq!(ev.s, 1.0 + 4.0 * 2.0);
    assert!((ev.s_delta - (9.0 - 0.3)).abs() < 1e-12);
}

#[test]
fn boundary_layer_zeroes_s_delta() {
    for s in [-0.3, -0.1, 0.0, 0.2, 0.3] {
        assert_eq!(s_delta(s, 0.3), 0.0);
    }
    assert!((s_delta(1.0, 0.3) - 0.7).abs() < 1e-15);
    assert!((s_delta(-1.0, 0.3) + 0.7).abs() < 1e-15);
}

#[test]
fn nn_inputs_are_scaled_with_a_bias_of_minus_one() {
    let ev = evaluate(&gains(), &SCALES, &level(12.0, 3.0), &REF, &adaptive(10));
    let want = [2.0 / 10.0, 1.0 / 5.0, 0.05 / 0.5, 0.01 / 0.2, 30.0 / 30.0, 2.0 / 5.0, 0.1 / 1.0, -1.0];
    for (i, want) in want.iter().enumerate() {
        assert!((ev.x_a[i] - want).abs() < 1e-15, "x_a[{i}]");
    }
}

#[test]
fn control_law_inverts_g_hat() {
    // (14): g_hat delta = -Y_hat + u_c, with g_hat = k_hat (-v^2 cos Theta).
    let a = some_weights();
    let s = Sensors { dy_e: 3.0, ..level(10.05, 3.0) };
    let ev = evaluate(&Gains { delta_max: 10.0, ..gains() }, &SCALES, &s, &REF, &a);
    let theta = (3.0f64 / 30.0).asin();
    let g_hat = a.k_hat * (-900.0 * theta.cos());
    assert!((g_hat * ev.delta_e - (-ev.y_hat + ev.u_c)).abs() < 1e-12);
    // u_c of (15) opposes S.
    assert!(ev.s > 0.3 && ev.u_c < 0.0);
    let bw: f64 = a.b_hat.iter().zip(&ev.w).map(|(b, w)| b * w).sum();
    assert!((ev.u_c + bw).abs() < 1e-15);
}

#[test]
fn saturation_clamps_and_the_k_law_uses_the_applied_value() {
    let mut a = adaptive(10);
    a.b_hat = [50.0, 0.0, 0.0, 0.0];
    let g = gains();
    let ev = evaluate(&g, &SCALES, &level(30.0, 0.0), &REF, &a);
    assert!(ev.delta_command.abs() > g.delta_max);
    assert_eq!(ev.delta_e.abs(), g.delta_max);
    let r = rates(&g, &ev, &a);
    assert!((r.k_hat - g.gamma_k * ev.s_delta * ev.g_factor * ev.delta_e).abs() < 1e-15);
}

#[test]
fn adaptation_laws_have_the_corrected_signs() {
    let g = gains();
    let a = some_weights();
    let ev = evaluate(&g, &SCALES, &level(12.0, 3.0), &REF, &a);
    assert!(ev.s_delta > 0.0);
    let r = rates(&g, &ev, &a);
    let f = &ev.forward;
    for j in 0..3 {
        // (16): the whole bracket times S_Delta.
        let want = g.gamma_ho * (f.s[j] - f.s_prime[j] * f.z[j]) * ev.s_delta;
        assert!((r.w_ho[j] - want).abs() < 1e-12);
        for i in 0..8 {
            // (17) transposed.
            let want = g.gamma_ih * ev.x_a[i] * ev.s_delta * a.network.w_ho[j] * f.s_prime[j];
            assert!((r.w_ih(j, i, &a.network) - want).abs() < 1e-12);
        }
    }
    // (19): b_hat never decreases.
    assert!(r.b_hat.iter().all(|&b| b > 0.0));
    let ev_neg = evaluate(&g, &SCALES, &level(8.0, 1.0), &REF, &a);
    assert!(ev_neg.s_delta < 0.0);
    assert!(rates(&g, &ev_neg, &a).b_hat.iter().all(|&b| b > 0.0));
    // Inside the boundary layer nothing adapts.
    let ev_in = evaluate(&g, &SCALES, &level(10.0, 2.1), &REF, &a);
    assert_eq!(ev_in.s_delta, 0.0);
    let r_in = rates(&g, &ev_in, &a);
    assert!(r_in.w_ho.iter().all(|&x| x == 0.0));
    assert!((0..3).all(|j| (0..8).all(|i| r_in.w_ih(j, i, &a.network) == 0.0)));
    assert_eq!((r_in.k_hat, r_in.b_hat), (0.0, [0.0; 4]));
}

#[test]
fn zero_weights_start_from_pure_compensation() {
    let ev = evaluate(&gains(), &SCALES, &level(12.0, 3.0), &REF, &adaptive(10));
    assert_eq!(ev.forward.y_hat, 0.0);
    assert_eq!(ev.delta_e, 0.0, "b_hat = 0 and W = 0 give no command at first");
}

#[test]
fn euler_step_adds_h_times_every_rate() {
    let g = Gains { sigma: 0.2, ..gains() };
    let a = some_weights();
    let ev = evaluate(&g, &SCALES, &level(12.0, 3.0), &REF, &a);
    let r = rates(&g, &ev, &a);
    let mut next = a.clone();
    let h = 0.01;
    euler_step(&mut next, &r, h, &g);
    for j in 0..3 {
        assert!((next.network.w_ho[j] - (a.network.w_ho[j] + h * r.w_ho[j])).abs() < 1e-15);
        for i in 0..8 {
            let want = a.network.w_ih(j, i) + h * r.w_ih(j, i, &a.network);
            assert!((next.network.w_ih(j, i) - want).abs() < 1e-15, "({j}, {i})");
        }
    }
    for i in 0..4 {
        assert!((next.b_hat[i] - (a.b_hat[i] + h * r.b_hat[i])).abs() < 1e-15);
    }
    assert!((next.k_hat - project_k(a.k_hat + h * r.k_hat, &g)).abs() < 1e-18);
}

#[test]
fn projection_keeps_k_hat_in_range_with_its_sign() {
    let g = gains();
    let mut a = adaptive(10);
    // Drive k_hat hard both ways: it stays within [k_min, k_max] < 0.
    for (push, bound) in [(1e6, g.k_max), (-1e6, g.k_min)] {
        let ev = evaluate(&g, &SCALES, &level(12.0, 3.0), &REF, &a);
        let mut r = rates(&g, &ev, &a);
        r.k_hat = push;
        euler_step(&mut a, &r, 0.01, &g);
        assert_eq!(a.k_hat, bound);
        assert!(a.k_hat < 0.0);
    }
}

#[test]
fn sigma_modification_pulls_every_estimate_towards_zero() {
    let a = some_weights();
    let sigma = 0.3;
    // Inside the boundary layer only the leakage acts: rate = -sigma Gamma W.
    let g = Gains { sigma, ..gains() };
    let ev = evaluate(&g, &SCALES, &level(10.0, 2.1), &REF, &a);
    assert_eq!(ev.s_delta, 0.0);
    let r = rates(&g, &ev, &a);
    for j in 0..3 {
        assert!((r.w_ho[j] + sigma * g.gamma_ho * a.network.w_ho[j]).abs() < 1e-15);
        for i in 0..8 {
            assert!((r.w_ih(j, i, &a.network) + sigma * g.gamma_ih * a.network.w_ih(j, i)).abs() < 1e-15);
        }
    }
    for i in 0..4 {
        assert!((r.b_hat[i] + sigma * g.gamma_w * a.b_hat[i]).abs() < 1e-15);
    }
    // Outside it, the paper's rate plus the same leakage.
    let paper = rates(&gains(), &evaluate(&gains(), &SCALES, &level(12.0, 3.0), &REF, &a), &a);
    let leaky = rates(&g, &evaluate(&g, &SCALES, &level(12.0, 3.0), &REF, &a), &a);
    assert!((leaky.w_ho[1] - (paper.w_ho[1] - sigma * g.gamma_ho * a.network.w_ho[1])).abs() < 1e-12);
    assert_eq!(leaky.k_hat, paper.k_hat, "k_hat has its projection instead");
}

#[test]
fn known_terms_add_lambda_s_plus_lambda_de_minus_reference_acceleration() {
    let a = some_weights();
    let paper = evaluate(&gains(), &SCALES, &level(12.0, 3.0), &REF, &a);
    let known = evaluate(&Gains { known_terms: true, ..gains() }, &SCALES, &level(12.0, 3.0), &REF, &a);
    let want = paper.y_hat + 1.0 * paper.s + 4.0 * paper.de - REF.ddy;
    assert!((known.y_hat - want).abs() < 1e-12);
}

/// The Lyapunov function V of eqs. (20)-(21) on a test plant of form (2)
/// whose f and g are known and whose Y (7) the network represents exactly:
/// with W_ih frozen at 0 every hidden unit outputs 1/2, so Y = C is matched
/// by W*_ho = 2C/p and the residual Psi of (10) vanishes (b* = 0).
#[test]
fn lyapunov_function_does_not_increase_outside_the_boundary_layer() {
    let p = 10;
    let c = 0.8; // Y(x) = C
    let k_true = 0.6 * K29;
    let g = Gains { gamma_ih: 0.0, delta_max: 10.0, ..gains() };
    let w_star = 2.0 * c / p as f64;
    let tau = 5.0;
    let y_cmd = 20.0;
    let mut a = adaptive(p);
    let (mut y, mut dy) = (0.0, 0.0);
    let mut reference = Reference { y: 0.0, dy: 0.0 };
    let v = 30.0;
    let lyapunov = |a: &Adaptive, ev: &Evaluation| {
        let w_tilde: f64 = a.network.w_ho.iter().map(|w| (w_star - w).powi(2)).sum();
        let k_tilde = a.k_hat - k_true;
        let b2: f64 = a.b_hat.iter().map(|b| b * b).sum();
        0.5 * ev.s_delta.powi(2)
            + 0.5 * w_tilde / g.gamma_ho
            + 0.5 * k_tilde * k_tilde / g.gamma_k
            + 0.5 * b2 / g.gamma_w
    };
    let dt = 2e-4;
    let mut v_prev = f64::INFINITY;
    let (mut first, mut outside, mut max_rise) = (None, 0, 0.0f64);
    for _ in 0..(10.0 / dt) as usize {
        let (ry, rdy, rddy) = reference.output(y_cmd, tau);
        let sig = ReferenceSignal { y: ry, dy: rdy, ddy: rddy };
        let sensors = Sensors { y_e: y, dy_e: dy, theta: 0.0, omega_z1: 0.0, v };
        let ev = evaluate(&g, &SCALES, &sensors, &sig, &a);
        let big_v = lyapunov(&a, &ev);
        first.get_or_insert(big_v);
        if ev.s_delta != 0.0 {
            outside += 1;
            if v_prev.is_finite() {
                max_rise = max_rise.max(big_v - v_prev);
            }
        }
        v_prev = big_v;
        // The plant: y'' = f + g delta, with f chosen so that Y = Lambda S + f - y_em'' + lambda e' = C.
        let f = c - g.big_lambda * ev.s + rddy - g.lambda * ev.de;
        let path = (dy / v).asin();
        let g_true = k_true * (-v * v * path.cos());
        let ddy = f + g_true * ev.delta_e;
        let r = rates(&g, &ev, &a);
        euler_step(&mut a, &r, dt, &g);
        y += dt * dy;
        dy += dt * ddy;
        reference = reference.advance(y_cmd, tau, dt);
    }
    assert!(outside > 1000, "the test must spend time outside the boundary layer");
    // Non-increasing up to the O(dt^2) error of the Euler discretisation.
    assert!(max_rise < 1e-6, "V rose by {max_rise}");
    assert!(v_prev < 0.9 * first.unwrap(), "V must decrease: {} -> {v_prev}", first.unwrap());
}

#[test]
fn the_out_of_place_euler_step_is_the_in_place_one_bit_for_bit() {
    let g = Gains { sigma: 0.2, ..gains() };
    let a = some_weights();
    let ev = evaluate(&g, &SCALES, &level(12.0, 3.0), &REF, &a);
    let r = rates(&g, &ev, &a);
    let mut in_place = a.clone();
    euler_step_projected(&mut in_place, &r, 0.01, g.k_min, g.k_max);
    let mut next = adaptive(3);
    euler_step_projected_into(&a, &r, 0.01, g.k_min, g.k_max, &mut next);
    let bits = |x: &Adaptive| -> Vec<u64> {
        let n = &x.network;
        n.w_ih_t.iter().chain(n.w_ho.iter()).chain(&x.b_hat).chain([&x.k_hat]).map(|v| v.to_bits()).collect()
    };
    assert_eq!(bits(&next), bits(&in_place));
    assert_ne!(bits(&next), bits(&a), "the step must move the estimates");
}
