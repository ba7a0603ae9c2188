//! The Otter's hull in the horizontal plane: its mass and damping matrices and its
//! Coriolis–centripetal and cross-flow forces, derived from the parameters of `otter.py` in
//! T. I. Fossen's Python Vehicle Simulator (commit c717e07, 2025; the model of T. I. Fossen,
//! *Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed., Wiley 2021, ch. 3, 6
//! and 7). The 6-DOF rigid-body matrices are built as `otter.py` builds them, in its frame (x
//! forward, y starboard, z down), and the surge, sway and yaw rows and columns kept: the model
//! with heave, roll and pitch held at rest. This project's body frame has y to port and yaw
//! positive to port, a mirror of Fossen's in which the same matrices hold (the hull is symmetric
//! about its centreline, `y_g = 0`).

use nalgebra::{Matrix3, Matrix6, Vector3};

/// Acceleration of gravity, m/s² (`otter.py`).
pub const G: f64 = 9.81;
/// Density of water, kg/m³: 1025 in `otter.py`'s hydrostatics, 1026 in its cross-flow drag.
const RHO: f64 = 1025.0;
const RHO_CROSSFLOW: f64 = 1026.0;

/// The skew-symmetric matrix of `a`: `S(a) b = a × b`.
fn skew(a: Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// The system transformation `H(r) = [I, S(r)ᵀ; 0, I]` from the centre of gravity at `r` to
/// the body origin (Fossen 2021, eq. 3.44).
fn transform(r: Vector3<f64>) -> Matrix6<f64> {
    let mut h = Matrix6::identity();
    h.fixed_view_mut::<3, 3>(0, 3).copy_from(&skew(r).transpose());
    h
}

/// The surge, sway and yaw rows and columns of a 6-DOF matrix.
fn planar(m: &Matrix6<f64>) -> Matrix3<f64> {
    let k = [0, 1, 5];
    Matrix3::from_fn(|i, j| m[(k[i], k[j])])
}

/// Hoerner's 2D cross-flow drag coefficient of a section of beam `b` and draft `t`, interpolated
/// in his curve against `b / 2t` as `otter.py` digitised it (S. F. Hoerner, *Fluid-Dynamic
/// Drag*, 1965).
pub fn hoerner(b: f64, t: f64) -> f64 {
    const X: [f64; 20] = [
        0.0109, 0.1766, 0.3530, 0.4519, 0.4728, 0.4929, 0.4933, 0.5585, 0.6464, 0.8336, 0.9880, 1.3081, 1.6392, 1.8600,
        2.3129, 2.6000, 3.0088, 3.4508, 3.7379, 4.0031,
    ];
    const Y: [f64; 20] = [
        1.9661, 1.9657, 1.8976, 1.7872, 1.5837, 1.2786, 1.2108, 1.0836, 0.9986, 0.8796, 0.8284, 0.7599, 0.6914, 0.6571,
        0.6307, 0.5962, 0.5868, 0.5859, 0.5599, 0.5593,
    ];
    let x = b / (2.0 * t);
    if x <= X[0] {
        return Y[0];
    }
    let k = X.partition_point(|&xk| xk < x);
    if k >= X.len() {
        return Y[X.len() - 1];
    }
    let w = (x - X[k - 1]) / (X[k] - X[k - 1]);
    Y[k - 1] + w * (Y[k] - Y[k - 1])
}

/// The hull's planar model: `M ν̇ = τ − C(ν) ν − D ν − d_N(r) + τ_cf(ν)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hull {
    /// The inverse of the mass matrix `M = M_RB + M_A` (surge, sway, yaw), 1/kg and 1/(kg·m²).
    pub m_inv: Matrix3<f64>,
    /// The mass matrix itself.
    pub m: Matrix3<f64>,
    /// `C_RB(ν)` per unit yaw rate: the rigid-body Coriolis–centripetal matrix is `r` times this
    /// (it depends on the angular velocity only, and here that is the yaw rate).
    pub c_rb_per_r: Matrix3<f64>,
    /// The surge and sway added masses `−X_u̇`, `−Y_v̇`, kg, of `C_A(ν)` (Munk moment included).
    pub added: (f64, f64),
    /// Linear damping `−X_u`, `−Y_v`, `−N_r`: N·s/m, N·s/m, N·m·s.
    pub damping: Vector3<f64>,
    /// Quadratic yaw damping coefficient, N·m·s² (`otter.py`: ten times `−N_r`).
    pub yaw_quadratic: f64,
    /// Length, m, and the cross-flow drag's `½ ρ T C_d dx` per strip, kg/m² · m.
    pub length: f64,
    pub crossflow: f64,
}

/// Number of strips of the cross-flow integral (`otter.py`: 20 intervals, 21 points).
const STRIPS: usize = 20;

/// What sets the hull's matrices (the parameters [`super::super::dynamics`] names).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HullSpec {
    /// Hull and payload mass, kg.
    pub mass: f64,
    pub payload: f64,
    /// Top speed at the full bollard thrust of 24.4 kg·g, m/s (sets the surge damping).
    pub top_speed: f64,
    /// Sway and yaw time constants, s (set the sway and yaw damping).
    pub sway_time_constant: f64,
    pub yaw_time_constant: f64,
}

impl Default for HullSpec {
    /// `otter.py`'s: a 55 kg hull with a 25 kg payload, 6 knots flat out, 1 s in sway and yaw.
    fn default() -> Self {
        HullSpec {
            mass: 55.0,
            payload: 25.0,
            top_speed: 6.0 * 0.5144,
            sway_time_constant: 1.0,
            yaw_time_constant: 1.0,
        }
    }
}

impl Hull {
    /// The Otter of `otter.py`: its hull of 2.0 m × 1.08 m on two pontoons with its payload,
    /// its added masses by "best practice" ratios, linear damping from its top speed at 24.4
    /// kg·g of thrust and its time constants in sway and yaw.
    pub fn fossen() -> Hull {
        Hull::new(&HullSpec::default())
    }

    /// The hull of `spec` with `otter.py`'s geometry and ratios.
    pub fn new(spec: &HullSpec) -> Hull {
        let (m, payload) = (spec.mass, spec.payload);
        let (length, beam) = (2.0, 1.08);
        let r_payload = Vector3::new(0.05, 0.0, -0.35);
        let r_hull = Vector3::new(0.2, 0.0, -0.2);
        let r_g = (r_hull * m + r_payload * payload) / (m + payload);
        let (s_g, s_p) = (skew(r_g), skew(r_payload));
        let gyration = Vector3::new(0.4 * beam, 0.25 * length, 0.25 * length);
        let ig_cg = Matrix3::from_diagonal(&gyration.component_mul(&gyration)) * m;
        let ig = ig_cg - s_g * s_g * m - s_p * s_p * payload;
        let mut mrb_cg = Matrix6::zeros();
        mrb_cg.fixed_view_mut::<3, 3>(0, 0).fill_with_identity();
        mrb_cg.fixed_view_mut::<3, 3>(0, 0).scale_mut(m + payload);
        mrb_cg.fixed_view_mut::<3, 3>(3, 3).copy_from(&ig);
        let h = transform(r_g);
        let mrb = h.transpose() * mrb_cg * h;
        let added = (0.1 * m, 1.5 * m);
        let n_rdot = 1.7 * ig[(2, 2)];
        let mass = planar(&mrb) + Matrix3::from_diagonal(&Vector3::new(added.0, added.1, n_rdot));
        // C_RB at CG for ν₂ = (0, 0, 1), moved to the origin as otter.py does.
        let mut crb_cg = Matrix6::zeros();
        let unit_r = Vector3::new(0.0, 0.0, 1.0);
        crb_cg
            .fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(skew(unit_r) * (m + payload)));
        crb_cg.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-skew(ig * unit_r)));
        let c_rb_per_r = planar(&(h.transpose() * crb_cg * h));
        let damping = Vector3::new(
            24.4 * G / spec.top_speed,
            mass[(1, 1)] / spec.sway_time_constant,
            mass[(2, 2)] / spec.yaw_time_constant,
        );
        // Draft of the two pontoons (beam 0.25 m, block coefficient 0.4) displacing the mass.
        let (b_pontoon, cb) = (0.25, 0.4);
        let draft = (m + payload) / RHO / (2.0 * cb * b_pontoon * length);
        let dx = length / STRIPS as f64;
        Hull {
            // A mass matrix is positive definite: the inverse exists.
            m_inv: mass.try_inverse().unwrap_or_else(Matrix3::zeros),
            m: mass,
            c_rb_per_r,
            added,
            damping,
            yaw_quadratic: 10.0 * damping.z,
            length,
            crossflow: 0.5 * RHO_CROSSFLOW * draft * hoerner(b_pontoon, draft) * dx,
        }
    }

    /// The hydrodynamic and Coriolis forces on the hull moving at `ν = (u, v, r)` through the
    /// water: `−C(ν) ν − D ν − d_N(r) + τ_cf(ν)`, N and N·m.
    pub fn forces(&self, nu: Vector3<f64>) -> Vector3<f64> {
        let (u, v, r) = (nu.x, nu.y, nu.z);
        let (a11, a22) = self.added;
        // C_A(ν) of a diagonal added mass (Fossen 2021, eq. 6.54, with the Munk moment).
        let c_a = Matrix3::new(0.0, 0.0, -a22 * v, 0.0, 0.0, a11 * u, a22 * v, -a11 * u, 0.0);
        let coriolis = (self.c_rb_per_r * r + c_a) * nu;
        let linear = self.damping.component_mul(&nu);
        let quadratic = self.yaw_quadratic * r.abs() * r;
        let (y_cf, n_cf) = self.crossflow(v, r);
        Vector3::new(
            -coriolis.x - linear.x,
            -coriolis.y - linear.y + y_cf,
            -coriolis.z - linear.z - quadratic + n_cf,
        )
    }

    /// The cross-flow drag's sway force and yaw moment, by strip theory over the length: each
    /// strip at `x` sees the cross flow `v + x r` (Fossen 2021, §6.7).
    pub fn crossflow(&self, v: f64, r: f64) -> (f64, f64) {
        let dx = self.length / STRIPS as f64;
        let (mut y, mut n) = (0.0, 0.0);
        for i in 0..=STRIPS {
            let x = -self.length / 2.0 + i as f64 * dx;
            let flow = v + x * r;
            let drag = self.crossflow * flow.abs() * flow;
            y -= drag;
            n -= x * drag;
        }
        (y, n)
    }
}
