//! The 23 coefficients of eq. (1), derived from a physical description of a
//! 6.6 m torpedo-shaped vehicle (spec section 1: the paper's reference \[14\],
//! where its k's come from, is not available).

/// The coefficients k_i of eq. (1), named as in the paper.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Coefficients {
    pub k11: f64,
    pub k14: f64,
    pub k18: f64,
    pub k21: f64,
    pub k22: f64,
    pub k231: f64,
    pub k232: f64,
    pub k24: f64,
    pub k25: f64,
    pub k26: f64,
    pub k27: f64,
    pub k28: f64,
    pub k29: f64,
    pub k301: f64,
    pub k302: f64,
    pub k31: f64,
    pub k32: f64,
    pub k34: f64,
    pub k35: f64,
    pub k36: f64,
    pub k37: f64,
    pub k38: f64,
    pub k39: f64,
}

/// Standard gravity, m/s^2.
pub const G: f64 = 9.81;

/// The physical table of spec section 1 (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vehicle {
    /// Water density rho, kg/m^3.
    pub rho: f64,
    /// Length L and diameter D, m.
    pub length: f64,
    pub diameter: f64,
    /// Mass m, kg; axial added mass lambda11, kg.
    pub mass: f64,
    pub lambda11: f64,
    /// Drag C_D, lift slope C_Ya, lift per pitch rate C_Yw (per L/v).
    pub c_d: f64,
    pub c_ya: f64,
    pub c_yw: f64,
    /// Pitch-moment slopes m_za, m_zw (per L/v), m_zd.
    pub m_za: f64,
    pub m_zw: f64,
    pub m_zd: f64,
    /// Control-force slope C_Yd: + for a forward depth plane, - for a stern plane.
    pub c_yd: f64,
    /// Metacentric height h, m.
    pub metacentric_height: f64,
    /// Design speed, m/s: thrust T balances drag there.
    pub design_speed: f64,
}

impl Vehicle {
    /// The default: forward depth plane (C_Yd = +0.4), minimum phase.
    pub const FORWARD_PLANE: Vehicle = Vehicle {
        rho: 1025.0,
        length: 6.6,
        diameter: 0.533,
        mass: 1600.0,
        lambda11: 80.0,
        c_d: 0.15,
        c_ya: 2.0,
        c_yw: 1.0,
        m_za: -0.1,
        m_zw: -0.6,
        m_zd: 0.18,
        c_yd: 0.4,
        metacentric_height: 0.01,
        design_speed: 30.0,
    };

    /// The stern-plane variant (C_Yd = -0.4): non-minimum phase, a zero at
    /// +6.44; the paper's controller cannot dive it (documented limitation).
    pub const STERN_PLANE: Vehicle = Vehicle { c_yd: -0.4, ..Vehicle::FORWARD_PLANE };

    /// Reference area S = pi D^2 / 4.
    pub fn area(&self) -> f64 {
        std::f64::consts::PI * self.diameter * self.diameter / 4.0
    }

    /// The k's of eq. (1) (spec section 1, with q1 = rho S / 2). Weight
    /// equals buoyancy, so every k not listed is 0.
    pub fn coefficients(&self) -> Coefficients {
        let s = self.area();
        let l = self.length;
        let q1 = 0.5 * self.rho * s;
        let lambda22 = self.rho * s * l;
        let j = 0.9 * self.mass * l * l / 12.0;
        let lambda66 = lambda22 * l * l / 12.0;
        let m_x = self.mass + self.lambda11;
        let m_y = self.mass + lambda22;
        let j_z = j + lambda66;
        let thrust = q1 * self.design_speed * self.design_speed * self.c_d;
        Coefficients {
            k11: -q1 * self.c_d / m_x,
            k18: thrust / m_x,
            k21: -q1 * self.c_ya / m_y,
            k22: 1.0 - q1 * l * self.c_yw / m_y,
            k232: -thrust / m_y,
            k29: -q1 * self.c_yd / m_y,
            k31: q1 * l * self.m_za / j_z,
            k32: q1 * l * l * self.m_zw / j_z,
            k37: -self.mass * G * self.metacentric_height / j_z,
            k39: q1 * l * self.m_zd / j_z,
            ..Coefficients::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, printed_digits: i32) {
        // The spec prints 6 significant digits: agree to half a unit of the last.
        let scale = 10f64.powi(b.abs().log10().floor() as i32 - printed_digits + 1);
        assert!((a - b).abs() <= 0.5 * scale, "{a} vs {b}");
    }

    #[test]
    fn forward_plane_matches_the_spec_values() {
        let k = Vehicle::FORWARD_PLANE.coefficients();
        close(k.k11, -0.0102099, 6);
        close(k.k18, 9.18888, 6);
        close(k.k21, -0.0735509, 6);
        close(k.k22, 0.757282, 6);
        close(k.k232, -4.96468, 6);
        close(k.k29, -0.0147102, 6);
        close(k.k31, -0.00704917, 6);
        close(k.k32, -0.279147, 6);
        close(k.k37, -0.0146604, 6);
        close(k.k39, 0.0126885, 6);
        for zero in [k.k14, k.k231, k.k24, k.k25, k.k26, k.k27, k.k28, k.k301, k.k302, k.k34, k.k35, k.k36, k.k38] {
            assert_eq!(zero, 0.0);
        }
    }

    #[test]
    fn thrust_balances_drag_at_the_design_speed() {
        // dv/dt = k11 v^2 + k18 cos(alpha) = 0 at v = 30, alpha = 0.
        let k = Vehicle::FORWARD_PLANE.coefficients();
        assert!((k.k11 * 900.0 + k.k18).abs() < 1e-12);
    }

    #[test]
    fn stern_plane_flips_only_the_plane_force() {
        let f = Vehicle::FORWARD_PLANE.coefficients();
        let s = Vehicle::STERN_PLANE.coefficients();
        assert_eq!(s.k29, -f.k29);
        assert!(s.k29 > 0.0);
        assert_eq!(Coefficients { k29: f.k29, ..s }, f);
    }
}
