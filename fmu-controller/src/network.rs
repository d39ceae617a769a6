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
        // z_j = (column j of W_ih^T) . x_a, a fixed-size dot product.
        for j in 0..self.hidden() {
            let z = self.w_ih_t.fixed_view::<N_INPUTS, 1>(0, j).dot(x_a);
            let s = sigmoid(z);
            out.z[j] = z;
            out.s[j] = s;
            out.s_prime[j] = s * (1.0 - s);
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

    #[test]
    fn zero_weights_give_zero_output_and_half_activations() {
        let n = Network::zeros(10);
        let f = n.forward(&InputVector::from_element(0.7));
        assert_eq!(f.y_hat, 0.0);
        assert!(f.s.iter().all(|&s| s == 0.5));
        assert_eq!(n.norms(), (0.0, 0.0));
    }
}
