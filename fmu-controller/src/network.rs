//! The three-layer feedforward network of eq. (3): Y_hat = W_ho s(W_ih x_a).

use nalgebra::{Const, DVector, Dyn, OMatrix, SVector};

/// Number of NN inputs: 7 signals and the bias -1 (spec erratum 9).
pub const N_INPUTS: usize = 8;
pub type InputVector = SVector<f64, N_INPUTS>;
/// W_ih transposed, the form eq. (17) is written in: one column of n+1 = 8
/// input weights per hidden neuron, so each neuron's weights are contiguous
/// and fixed-size.
pub type InputWeightsT = OMatrix<f64, Const<N_INPUTS>, Dyn>;

/// The sigmoid s(z) = 1 / (1 + exp(-z)) of section 3.
pub fn sigmoid(z: f64) -> f64 {
    1.0 / (1.0 + (-z).exp())
}

/// Its derivative s'(z) = s(z) (1 - s(z)), the diagonal of s' in eq. (9).
pub fn sigmoid_derivative(z: f64) -> f64 {
    let s = sigmoid(z);
    s * (1.0 - s)
}

/// The dot product of two 8-vectors summed exactly as nalgebra's `dot`
/// sums them (eight accumulators started at 0, then combined pairwise into
/// a total started at 0), so the forward pass is bit-identical to
/// `fixed_view::<8, 1>(..).dot(x_a)` without its view and bounds checks.
#[inline]
fn dot8(w: &[f64; N_INPUTS], x: &[f64; N_INPUTS]) -> f64 {
    let acc = |k: usize| 0.0 + w[k] * x[k];
    let mut res = 0.0;
    res += acc(0) + acc(4);
    res += acc(1) + acc(5);
    res += acc(2) + acc(6);
    res += acc(3) + acc(7);
    res
}

/// The network's weights: W_ih (p x (n+1), stored transposed) and W_ho
/// (1 x p, stored as a p-vector).
#[derive(Debug, Clone, PartialEq)]
pub struct Network {
    pub w_ih_t: InputWeightsT,
    pub w_ho: DVector<f64>,
}

/// One forward pass: hidden pre-activations z = W_ih x_a, s(z), s'(z) and
/// the output.
#[derive(Debug, Clone, PartialEq)]
pub struct Forward {
    pub z: DVector<f64>,
    pub s: DVector<f64>,
    pub s_prime: DVector<f64>,
    pub y_hat: f64,
}

impl Forward {
    pub fn zeros(hidden: usize) -> Self {
        Forward { z: DVector::zeros(hidden), s: DVector::zeros(hidden), s_prime: DVector::zeros(hidden), y_hat: 0.0 }
    }
}

impl Network {
    /// All weights 0, as in the paper's case study.
    pub fn zeros(hidden: usize) -> Self {
        Network { w_ih_t: InputWeightsT::zeros_generic(Const::<N_INPUTS>, Dyn(hidden)), w_ho: DVector::zeros(hidden) }
    }

    pub fn hidden(&self) -> usize {
        self.w_ho.len()
    }

    /// W_ih(j, i): weight of input i into hidden neuron j.
    pub fn w_ih(&self, j: usize, i: usize) -> f64 {
        self.w_ih_t[(i, j)]
    }

    pub fn forward(&self, x_a: &InputVector) -> Forward {
        let mut out = Forward::zeros(self.hidden());
        self.forward_into(x_a, &mut out);
        out
    }

    /// The forward pass into `out`'s buffers (no allocation once sized).
    pub fn forward_into(&self, x_a: &InputVector, out: &mut Forward) {
        if out.z.len() != self.hidden() {
            *out = Forward::zeros(self.hidden());
        }
        let x: &[f64; N_INPUTS] = x_a.as_slice().try_into().expect("x_a has N_INPUTS elements");
        // Neuron j: z_j = (column j of W_ih^T) . x_a, s_j = s(z_j), s'_j = s_j (1 - s_j).
        let columns = self.w_ih_t.as_slice().chunks_exact(N_INPUTS);
        let outputs = out.z.as_mut_slice().iter_mut().zip(out.s.as_mut_slice()).zip(out.s_prime.as_mut_slice());
        for (column, ((z_j, s_j), s_prime_j)) in columns.zip(outputs) {
            let z = dot8(column.try_into().expect("chunks of N_INPUTS"), x);
            let s = sigmoid(z);
            *z_j = z;
            *s_j = s;
            *s_prime_j = s * (1.0 - s);
        }
        out.y_hat = self.w_ho.dot(&out.s);
    }

    /// Frobenius norms ||W_ih||_F, ||W_ho||_F.
    pub fn norms(&self) -> (f64, f64) {
        let squares = |w: &[f64]| w.iter().map(|x| x * x).sum::<f64>().sqrt();
        (squares(self.w_ih_t.as_slice()), squares(self.w_ho.as_slice()))
    }

    /// From W_ih in row-major order (= W_ih^T column-major) and W_ho.
    pub fn from_parts(hidden: usize, w_ih_row_major: &[f64], w_ho: &[f64]) -> Self {
        Network {
            w_ih_t: InputWeightsT::from_column_slice_generic(Const::<N_INPUTS>, Dyn(hidden), w_ih_row_major),
            w_ho: DVector::from_column_slice(w_ho),
        }
    }

    /// Whether every weight is finite (a NaN or infinity anywhere makes the
    /// sum non-finite; a plain sum is much cheaper than testing each).
    pub fn is_finite(&self) -> bool {
        (self.w_ih_t.as_slice().iter().sum::<f64>() + self.w_ho.as_slice().iter().sum::<f64>()).is_finite()
    }

    /// Overwrite with `other`'s weights, reusing the buffers when the sizes match.
    pub fn copy_from(&mut self, other: &Network) {
        if self.hidden() == other.hidden() {
            self.w_ih_t.as_mut_slice().copy_from_slice(other.w_ih_t.as_slice());
            self.w_ho.as_mut_slice().copy_from_slice(other.w_ho.as_slice());
        } else {
            *self = other.clone();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sigmoid_derivative_matches_finite_differences() {
        for z in [-8.0, -2.0, -0.5, 0.0, 0.3, 1.0, 4.0, 10.0] {
            let h = 1e-5;
            let fd = (sigmoid(z + h) - sigmoid(z - h)) / (2.0 * h);
            assert!((sigmoid_derivative(z) - fd).abs() < 1e-9, "z = {z}: {} vs {fd}", sigmoid_derivative(z));
        }
        assert_eq!(sigmoid(0.0), 0.5);
        assert_eq!(sigmoid_derivative(0.0), 0.25);
    }

    #[test]
    fn forward_pass_is_w_ho_times_sigmoid_of_w_ih_x() {
        let mut n = Network::zeros(2);
        n.w_ih_t[(0, 0)] = 1.0;
        n.w_ih_t[(7, 1)] = -2.0;
        n.w_ho[0] = 3.0;
        n.w_ho[1] = -1.0;
        let mut x = InputVector::zeros();
        x[0] = 0.5;
        x[7] = -1.0;
        let f = n.forward(&x);
        let want = 3.0 * sigmoid(0.5) - sigmoid(2.0);
        assert!((f.y_hat - want).abs() < 1e-15);
        assert_eq!(f.z.as_slice(), &[0.5, 2.0]);
        assert!((f.s_prime[1] - sigmoid_derivative(2.0)).abs() < 1e-15);
    }

    /// dot8 is nalgebra's dot, bit for bit (signed zeros, cancellation,
    /// huge and tiny magnitudes), so the forward pass did not change.
    #[test]
    fn dot8_is_nalgebras_dot_bit_for_bit() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let mantissa = (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            let exponent = ((seed & 0xff) as i32 % 40) - 20;
            mantissa * 2f64.powi(exponent)
        };
        let specials = [0.0, -0.0, 1e300, -1e300, 1e-300, 1.0, -1.0, 3.0];
        for trial in 0..2000 {
            let mut w = [0.0; N_INPUTS];
            let mut x = [0.0; N_INPUTS];
            for k in 0..N_INPUTS {
                w[k] = if trial % 7 == 0 { specials[(trial + k) % 8] } else { next() };
                x[k] = if trial % 5 == 0 { specials[(trial * 3 + k) % 8] } else { next() };
            }
            let want = nalgebra::SVector::<f64, N_INPUTS>::from(w).dot(&InputVector::from(x));
            assert_eq!(dot8(&w, &x).to_bits(), want.to_bits(), "w = {w:?}, x = {x:?}");
        }
    }

    #[test]
    fn zero_weights_give_zero_output_and_half_activations() {
        let n = Network::zeros(10);
        let f = n.forward(&InputVector::from_element(0.7));
        assert_eq!(f.y_hat, 0.0);
        assert!(f.s.iter().all(|&s| s == 0.5));
        assert_eq!(n.norms(), (0.0, 0.0));
    }
}
