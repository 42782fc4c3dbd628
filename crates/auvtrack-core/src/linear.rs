//! Trim and linearisation (docs/model.md §22): the equilibrium of a steady
//! run (straight and level, steady climb or descent, steady turn) and the
//! Jacobians ẋ ≈ A δx + B δu about a state and input.
//!
//! A vehicle enters through [`LinearModel`]: its state and input names and
//! its time-invariant right-hand side ẋ = f(x, u) in calm water (no
//! external disturbance, no current). Two models implement it:
//!
//! * [`VehicleParams`], the 5-DOF model of docs/model.md §3–§4 (the WL-II
//!   plant, nominal or true, and the controllers' nominal model of any
//!   vehicle): ten states (x y z θ ψ u v w q r), inputs (τu, τq, τr),
//!   analytic Jacobians;
//! * [`Remus100`], the 6-DOF REMUS 100 of docs/remus100.md §4: fifteen
//!   states (η, ν and the actuator states δr, δs, n), inputs the actuator
//!   commands (δr, δs, n) \[rad, rad, rpm\]; Jacobians by central
//!   differences with the step [`fd_step`].
//!
//! [`trim`] solves the equilibrium conditions of a [`TrimCondition`] by
//! Levenberg–Marquardt (Marquardt's diagonal scaling, so rpm and radians
//! need no hand scaling) and accepts a point only when every equilibrium
//! residual is within its tolerance.

use alloc::vec;
use alloc::vec::Vec;

use crate::columns::THETA;
use crate::invalid::{InvalidParameter, Rule};
use crate::model::{Attitude, State, VehicleParams};
use crate::remus100::{Remus100, Remus100State, WaterCurrent};

/// A vehicle as trim and linearisation see it: ẋ = f(x, u), time
/// invariant, in calm water.
pub trait LinearModel {
    /// Names of the state vector's components; must contain `x y z theta
    /// psi u`, which [`trim`] holds or solves for by name.
    fn state_names(&self) -> &'static [&'static str];

    /// Names of the inputs.
    fn input_names(&self) -> &'static [&'static str];

    /// How many of the leading states are outputs (C = \[I 0\], D = 0):
    /// the states a controller measures.
    fn outputs(&self) -> usize;

    /// ẋ = f(x, u) into `dx` (as many values as [`Self::state_names`]).
    fn derivatives(&self, x: &[f64], u: &[f64], dx: &mut [f64]);

    /// A = ∂f/∂x (n × n) and B = ∂f/∂u (n × m), row-major, at (x, u). The
    /// default is central differences ([`central_jacobians`]).
    fn jacobians(&self, x: &[f64], u: &[f64], a: &mut [f64], b: &mut [f64]) {
        central_jacobians(self, x, u, a, b);
    }

    /// The starting point of the trim search at surge `speed`: a state
    /// and inputs near the steady run (the solver moves every unknown).
    fn trim_guess(&self, speed: f64) -> (Vec<f64>, Vec<f64>);
}

/// The central-difference step for a variable of value `v`:
/// ε^(1/3) · max(1, |v|) with ε the f64 machine epsilon (≈ 6.1e-6 for
/// values up to 1 in size: radians, m/s, N; relative above, so an rpm of
/// 1000 steps by 6e-3). This balances the O(h²) truncation error against
/// the O(ε/h) rounding error of a central difference.
pub fn fd_step(v: f64) -> f64 {
    libm::cbrt(f64::EPSILON) * v.abs().max(1.0)
}

/// A and B of `model` at (x, u) by central differences D(h) with the
/// step h = [`fd_step`] of each variable, combined as 2 D(h/2) − D(h).
///
/// Why the combination: the quadratic drag terms |v| v of both models
/// are not twice differentiable at v = 0 (where a trim often puts sway,
/// heave and the rates), and there D(h) errs by O(h) (by exactly c h for
/// a term c |v| v), a relative error of 1e-2 on a weak sway damping.
/// 2 D(h/2) − D(h) cancels that error and keeps O(h²) elsewhere.
pub fn central_jacobians<M: LinearModel + ?Sized>(
    model: &M,
    x: &[f64],
    u: &[f64],
    a: &mut [f64],
    b: &mut [f64],
) {
    let (n, m) = (x.len(), u.len());
    let (mut plus, mut minus) = (vec![0.0; n], vec![0.0; n]);
    let (mut xx, mut uu) = (x.to_vec(), u.to_vec());
    // Column j of [A B]: variable j of (x, u), into `out` (n values).
    let mut column = |j: usize, out: &mut dyn FnMut(usize, f64)| {
        let value = if j < n { x[j] } else { u[j - n] };
        let h = fd_step(value);
        let mut difference = |h: f64, plus: &mut [f64], minus: &mut [f64]| {
            for (sign, out) in [(1.0, &mut *plus), (-1.0, &mut *minus)] {
                let moved = value + sign * h;
                if j < n {
                    xx[j] = moved
                } else {
                    uu[j - n] = moved
                }
                model.derivatives(&xx, &uu, out);
            }
            if j < n {
                xx[j] = value
            } else {
                uu[j - n] = value
            }
        };
        let (mut half_plus, mut half_minus) = (vec![0.0; n], vec![0.0; n]);
        difference(h, &mut plus, &mut minus);
        difference(0.5 * h, &mut half_plus, &mut half_minus);
        for i in 0..n {
            let full = (plus[i] - minus[i]) / (2.0 * h);
            let half = (half_plus[i] - half_minus[i]) / h;
            out(i, 2.0 * half - full);
        }
    };
    for j in 0..n {
        column(j, &mut |i, d| a[i * n + j] = d);
    }
    for j in 0..m {
        column(n + j, &mut |i, d| b[i * m + j] = d);
    }
}

/// The linearisation ẋ ≈ A δx + B δu, y = C δx + D δu about a point;
/// matrices row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Linearization {
    /// A = ∂f/∂x, n × n.
    pub a: Vec<f64>,
    /// B = ∂f/∂u, n × m.
    pub b: Vec<f64>,
    /// C = \[I 0\], p × n: the first p states are the outputs.
    pub c: Vec<f64>,
    /// D = 0, p × m.
    pub d: Vec<f64>,
    /// n, m, p.
    pub dims: (usize, usize, usize),
}

/// Why [`linearize`] refused its point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LinearizeError {
    /// A length is not the model's: its state and input counts.
    Length {
        /// The model's number of states.
        states: usize,
        /// The model's number of inputs.
        inputs: usize,
    },
    /// A value of the point breaks `rule`: a state or an input that is not
    /// finite ([`Rule::Finite`]), or the pitch θ at or beyond ±π/2, where
    /// the Euler kinematics are singular ([`Rule::BelowRightAngle`], the
    /// rule [`trim`] applies to a pitch).
    Invalid {
        /// `"state"` or `"inputs"`.
        argument: &'static str,
        /// The index in it.
        index: usize,
        /// The name of that state or input.
        name: &'static str,
        /// The value.
        value: f64,
        /// The rule it breaks.
        rule: Rule,
    },
}

impl core::fmt::Display for LinearizeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Length { states, inputs } => {
                write!(f, "the model has {states} states and {inputs} inputs")
            }
            Self::Invalid {
                argument,
                index,
                name,
                value,
                rule,
            } => write!(f, "{argument}[{index}] ({name}) = {value}: {rule}"),
        }
    }
}

impl core::error::Error for LinearizeError {}

/// A pitch angle the Euler kinematics are regular at: finite and
/// |θ| < π/2 (the rule of [`trim`]'s pitch and of [`linearize`]'s θ).
fn regular_pitch(theta: f64) -> bool {
    theta.is_finite() && theta.abs() < core::f64::consts::FRAC_PI_2
}

/// The linearisation of `model` at (`x`, `u`). Refused when a length is
/// not the model's, a state or input is not finite, or the state `theta`
/// is at or beyond ±π/2 (the kinematics' singularity: the Jacobians there
/// hold entries of 1e16, [`LinearizeError`]).
pub fn linearize<M: LinearModel + ?Sized>(
    model: &M,
    x: &[f64],
    u: &[f64],
) -> Result<Linearization, LinearizeError> {
    let (names, input_names) = (model.state_names(), model.input_names());
    let (n, m, p) = (names.len(), input_names.len(), model.outputs());
    if x.len() != n || u.len() != m {
        return Err(LinearizeError::Length {
            states: n,
            inputs: m,
        });
    }
    for (argument, values, names) in [("state", x, names), ("inputs", u, input_names)] {
        if let Some(index) = values.iter().position(|v| !v.is_finite()) {
            return Err(LinearizeError::Invalid {
                argument,
                index,
                name: names[index],
                value: values[index],
                rule: Rule::Finite,
            });
        }
    }
    if let Some(index) = names.iter().position(|&s| s == THETA.name)
        && !regular_pitch(x[index])
    {
        return Err(LinearizeError::Invalid {
            argument: "state",
            index,
            name: THETA.name,
            value: x[index],
            rule: Rule::BelowRightAngle,
        });
    }
    let (mut a, mut b) = (vec![0.0; n * n], vec![0.0; n * m]);
    model.jacobians(x, u, &mut a, &mut b);
    let mut c = vec![0.0; p * n];
    for i in 0..p {
        c[i * n + i] = 1.0;
    }
    Ok(Linearization {
        a,
        b,
        c,
        d: vec![0.0; p * m],
        dims: (n, m, p),
    })
}

/// How the vertical motion of a steady run is fixed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Vertical {
    /// The pitch angle θ \[rad\] (the depth rate follows).
    Pitch(f64),
    /// The depth rate ż \[m/s\], positive down (θ follows); 0 is level.
    DepthRate(f64),
}

/// The steady run a trim asks for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrimCondition {
    /// Surge velocity u \[m/s\] (> 0).
    pub speed: f64,
    /// Pitch or depth rate.
    pub vertical: Vertical,
    /// Yaw rate ψ̇ \[rad/s\]: 0 runs straight, else a steady turn.
    pub turn_rate: f64,
}

impl TrimCondition {
    /// Straight and level at surge `speed`.
    pub fn level(speed: f64) -> Self {
        Self {
            speed,
            vertical: Vertical::DepthRate(0.0),
            turn_rate: 0.0,
        }
    }

    fn validate(&self) -> Result<(), InvalidParameter> {
        let bad = |key, value, rule| Err(InvalidParameter { key, value, rule });
        if !(self.speed.is_finite() && self.speed > 0.0) {
            return bad("speed", self.speed, Rule::PositiveFinite);
        }
        if !self.turn_rate.is_finite() {
            return bad("turn_rate", self.turn_rate, Rule::Finite);
        }
        match self.vertical {
            Vertical::Pitch(p) if !regular_pitch(p) => bad("pitch", p, Rule::BelowRightAngle),
            Vertical::DepthRate(d) if !d.is_finite() => bad("depth_rate", d, Rule::Finite),
            _ => Ok(()),
        }
    }
}

/// A trimmed state and input.
#[derive(Clone, Debug, PartialEq)]
pub struct TrimPoint {
    /// The state (positions x, y, z and ψ at 0).
    pub state: Vec<f64>,
    /// The inputs.
    pub inputs: Vec<f64>,
    /// The largest equilibrium residual left (see [`trim`]).
    pub residual: f64,
    /// Solver iterations taken.
    pub iterations: u32,
}

/// Why a trim failed.
#[derive(Clone, Debug, PartialEq)]
pub enum TrimError {
    /// The condition itself is invalid.
    Invalid(InvalidParameter),
    /// The model lacks a state the condition names.
    MissingState(&'static str),
    /// No equilibrium found: the largest residual left, the equation it
    /// is in (a state's derivative, `psi` for the turn rate, `z` for the
    /// depth rate) and the iterations taken.
    NotConverged {
        /// max |residual| at the best point.
        residual: f64,
        /// The state whose equation has it.
        equation: &'static str,
        /// Iterations taken.
        iterations: u32,
    },
}

impl core::fmt::Display for TrimError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Invalid(p) => write!(f, "{p}"),
            Self::MissingState(s) => write!(f, "the model has no state `{s}`"),
            Self::NotConverged {
                residual,
                equation,
                iterations,
            } => write!(
                f,
                "trim did not converge: residual {residual:e} in the `{equation}` equation after {iterations} iterations (is the run within the vehicle's limits?)"
            ),
        }
    }
}

/// Largest equilibrium residual [`trim`] accepts (every derivative that
/// must vanish, and ψ̇, ż against their targets).
pub const TRIM_TOLERANCE: f64 = 1e-11;

/// Levenberg–Marquardt iterations at most.
const MAX_ITERATIONS: u32 = 200;

/// The equilibrium of `model` for `condition`: surge u = speed, ψ̇ the
/// turn rate, θ or ż as given, and every other derivative zero (the
/// positions x, y, z and ψ move freely and are reported as 0). The
/// unknowns are all other states and the inputs; the equations are as
/// many, so the Jacobian of the residual is square.
///
/// The search starts from [`LinearModel::trim_guess`]. When that fails
/// for a climbing or turning run, the run is reached by continuation:
/// [`CONTINUATION_STEPS`] runs whose turn rate and vertical target grow
/// in equal steps from straight and level, each started from the last
/// one's equilibrium.
pub fn trim<M: LinearModel + ?Sized>(
    model: &M,
    condition: &TrimCondition,
) -> Result<TrimPoint, TrimError> {
    condition.validate().map_err(TrimError::Invalid)?;
    let (x, u) = model.trim_guess(condition.speed);
    let direct = solve_trim(model, condition, x, u);
    if direct.is_ok() || *condition == TrimCondition::level(condition.speed) {
        return direct;
    }
    let (mut x, mut u) = model.trim_guess(condition.speed);
    let mut last = direct;
    for k in 0..=CONTINUATION_STEPS {
        let f = f64::from(k) / f64::from(CONTINUATION_STEPS);
        let partial = TrimCondition {
            speed: condition.speed,
            vertical: match condition.vertical {
                Vertical::Pitch(p) => Vertical::Pitch(f * p),
                Vertical::DepthRate(d) => Vertical::DepthRate(f * d),
            },
            turn_rate: f * condition.turn_rate,
        };
        last = solve_trim(model, &partial, x, u);
        match &last {
            Ok(point) => (x, u) = (point.state.clone(), point.inputs.clone()),
            Err(_) => return last,
        }
    }
    last
}

/// Runs of the continuation of [`trim`] after straight and level.
pub const CONTINUATION_STEPS: u32 = 10;

/// The Levenberg–Marquardt search of [`trim`] from the state `x` and
/// inputs `u`.
fn solve_trim<M: LinearModel + ?Sized>(
    model: &M,
    condition: &TrimCondition,
    mut x: Vec<f64>,
    mut u: Vec<f64>,
) -> Result<TrimPoint, TrimError> {
    let names = model.state_names();
    let index = |name: &'static str| {
        names
            .iter()
            .position(|n| *n == name)
            .ok_or(TrimError::MissingState(name))
    };
    use crate::columns::{PSI, U, X, Y, Z};
    let (ix, iy, iz, itheta, ipsi, iu) = (
        index(X.name)?,
        index(Y.name)?,
        index(Z.name)?,
        index(THETA.name)?,
        index(PSI.name)?,
        index(U.name)?,
    );
    let (n, m) = (names.len(), model.input_names().len());
    for i in [ix, iy, iz, ipsi] {
        x[i] = 0.0;
    }
    x[iu] = condition.speed;
    let pitch = match condition.vertical {
        Vertical::Pitch(p) => {
            x[itheta] = p;
            true
        }
        Vertical::DepthRate(_) => false,
    };
    // Unknowns: states other than the free positions, u and a given θ;
    // then the inputs.
    let unknown: Vec<usize> = (0..n)
        .filter(|&i| !([ix, iy, iz, ipsi, iu].contains(&i) || pitch && i == itheta))
        .chain(n..n + m)
        .collect();
    // Equations: every derivative but the positions', then ψ̇ and ż.
    let mut rows: Vec<usize> = (0..n)
        .filter(|&i| ![ix, iy, iz, ipsi].contains(&i))
        .collect();
    rows.push(ipsi);
    let depth_rate = match condition.vertical {
        Vertical::DepthRate(d) => {
            rows.push(iz);
            d
        }
        Vertical::Pitch(_) => 0.0,
    };
    let targets: Vec<f64> = rows
        .iter()
        .map(|&i| match i {
            _ if i == ipsi => condition.turn_rate,
            _ if i == iz => depth_rate,
            _ => 0.0,
        })
        .collect();
    let k = unknown.len();
    debug_assert_eq!(rows.len(), k);

    let mut dx = vec![0.0; n];
    let residual = |x: &[f64], u: &[f64], dx: &mut [f64], r: &mut [f64]| {
        model.derivatives(x, u, dx);
        for (ri, (&row, target)) in r.iter_mut().zip(rows.iter().zip(&targets)) {
            *ri = dx[row] - target;
        }
    };
    let norm = |r: &[f64]| r.iter().map(|v| v * v).sum::<f64>();
    let worst = |r: &[f64]| {
        r.iter().enumerate().fold((0.0_f64, 0), |(w, wi), (i, v)| {
            if v.abs() > w || v.is_nan() {
                (v.abs(), i)
            } else {
                (w, wi)
            }
        })
    };
    let mut r = vec![0.0; k];
    residual(&x, &u, &mut dx, &mut r);
    let (mut a, mut b) = (vec![0.0; n * n], vec![0.0; n * m]);
    let mut lambda = 1e-3;
    let mut iterations = 0;
    while worst(&r).0 > TRIM_TOLERANCE && iterations < MAX_ITERATIONS {
        iterations += 1;
        model.jacobians(&x, &u, &mut a, &mut b);
        // J[e][c] = ∂(f_row(e)) / ∂(unknown c).
        let jac: Vec<f64> = (0..k * k)
            .map(|idx| {
                let (e, c) = (rows[idx / k], unknown[idx % k]);
                if c < n {
                    a[e * n + c]
                } else {
                    b[e * m + (c - n)]
                }
            })
            .collect();
        let mut jtj = vec![0.0; k * k];
        let mut jtr = vec![0.0; k];
        for p in 0..k {
            for q in 0..k {
                jtj[p * k + q] = (0..k).map(|e| jac[e * k + p] * jac[e * k + q]).sum();
            }
            jtr[p] = -(0..k).map(|e| jac[e * k + p] * r[e]).sum::<f64>();
        }
        let before = norm(&r);
        let mut accepted = false;
        for _ in 0..30 {
            let mut sys = jtj.clone();
            for p in 0..k {
                sys[p * k + p] += lambda * jtj[p * k + p].max(f64::MIN_POSITIVE);
            }
            let Some(step) = solve(&mut sys, jtr.clone(), k) else {
                lambda *= 10.0;
                continue;
            };
            let (mut xt, mut ut) = (x.clone(), u.clone());
            for (c, s) in unknown.iter().zip(&step) {
                if *c < n { xt[*c] += s } else { ut[*c - n] += s }
            }
            let mut rt = vec![0.0; k];
            residual(&xt, &ut, &mut dx, &mut rt);
            if norm(&rt) < before {
                (x, u, r) = (xt, ut, rt);
                lambda = (lambda / 10.0).max(1e-12);
                accepted = true;
                break;
            }
            lambda *= 10.0;
        }
        if !accepted {
            break;
        }
    }
    let (residual, at) = worst(&r);
    if residual <= TRIM_TOLERANCE {
        Ok(TrimPoint {
            state: x,
            inputs: u,
            residual,
            iterations,
        })
    } else {
        Err(TrimError::NotConverged {
            residual,
            equation: names[rows[at]],
            iterations,
        })
    }
}

/// Solve the k × k system `a` s = `rhs` (row-major, overwritten) by
/// Gaussian elimination with partial pivoting; `None` if singular.
fn solve(a: &mut [f64], mut rhs: Vec<f64>, k: usize) -> Option<Vec<f64>> {
    for col in 0..k {
        let pivot =
            (col..k).max_by(|&i, &j| a[i * k + col].abs().total_cmp(&a[j * k + col].abs()))?;
        let p = a[pivot * k + col];
        if p == 0.0 || !p.is_finite() {
            return None;
        }
        if pivot != col {
            for c in 0..k {
                a.swap(pivot * k + c, col * k + c);
            }
            rhs.swap(pivot, col);
        }
        for row in col + 1..k {
            let f = a[row * k + col] / p;
            if f != 0.0 {
                for c in col..k {
                    a[row * k + c] -= f * a[col * k + c];
                }
                rhs[row] -= f * rhs[col];
            }
        }
    }
    for col in (0..k).rev() {
        let s: f64 = (col + 1..k).map(|c| a[col * k + c] * rhs[c]).sum();
        rhs[col] = (rhs[col] - s) / a[col * k + col];
    }
    rhs.iter().all(|v| v.is_finite()).then_some(rhs)
}

/// Inputs of the 5-DOF model.
pub const TAU_NAMES: [&str; 3] = crate::columns::names(crate::columns::APPLIED);

impl LinearModel for VehicleParams {
    fn state_names(&self) -> &'static [&'static str] {
        &State::FIELDS
    }

    fn input_names(&self) -> &'static [&'static str] {
        &TAU_NAMES
    }

    fn outputs(&self) -> usize {
        State::FIELDS.len()
    }

    fn derivatives(&self, x: &[f64], u: &[f64], dx: &mut [f64]) {
        let s = State::from_array(core::array::from_fn(|i| x[i]));
        let att = Attitude::of(s.theta, s.psi);
        let tau = [u[0], 0.0, 0.0, u[1], u[2]];
        let eta = s.kinematics_with(&att);
        let nu = self.accelerations(&s.nu(), att.sin_theta, &tau, &[0.0; 5]);
        dx[..5].copy_from_slice(&eta);
        dx[5..].copy_from_slice(&nu);
    }

    /// The analytic Jacobians of docs/model.md §22.
    fn jacobians(&self, x: &[f64], _u: &[f64], a: &mut [f64], b: &mut [f64]) {
        let s = State::from_array(core::array::from_fn(|i| x[i]));
        let Attitude {
            sin_theta: st,
            cos_theta: ct,
            sin_psi: sp,
            cos_psi: cp,
        } = Attitude::of(s.theta, s.psi);
        let (u, v, w, q, r) = (s.u, s.v, s.w, s.q, s.r);
        a.fill(0.0);
        b.fill(0.0);
        let mut set = |i: usize, j: usize, value: f64| a[i * 10 + j] = value;
        // Kinematics (§3): rows x y z θ ψ; columns θ=3 ψ=4 u=5 v=6 w=7 q=8 r=9.
        set(0, 3, -u * cp * st + w * cp * ct);
        set(0, 4, -u * sp * ct - v * cp - w * sp * st);
        set(0, 5, cp * ct);
        set(0, 6, -sp);
        set(0, 7, cp * st);
        set(1, 3, -u * sp * st + w * sp * ct);
        set(1, 4, u * cp * ct - v * sp + w * cp * st);
        set(1, 5, sp * ct);
        set(1, 6, cp);
        set(1, 7, sp * st);
        set(2, 3, -u * ct - w * st);
        set(2, 5, -st);
        set(2, 7, ct);
        set(3, 8, 1.0);
        set(4, 3, r * st / (ct * ct));
        set(4, 9, 1.0 / ct);
        // Dynamics (§4), each row divided by its inertia.
        let p = self;
        let rows: [&[(usize, f64)]; 5] = [
            &[
                (5, -p.d11 - 2.0 * p.du2 * u.abs()),
                (6, p.m22 * r),
                (7, -p.m33 * q),
                (8, -p.m33 * w),
                (9, p.m22 * v),
            ],
            &[
                (5, -p.m11 * r),
                (6, -p.d22 - 2.0 * p.dv2 * v.abs()),
                (9, -p.m11 * u),
            ],
            &[
                (5, p.m11 * q),
                (7, -p.d33 - 2.0 * p.dw2 * w.abs()),
                (8, p.m11 * u),
            ],
            &[
                (3, -p.gm * ct),
                (5, (p.m33 - p.m11) * w),
                (7, (p.m33 - p.m11) * u),
                (8, -p.d55 - 2.0 * p.dq2 * q.abs()),
            ],
            &[
                (5, (p.m11 - p.m22) * v),
                (6, (p.m11 - p.m22) * u),
                (9, -p.d66 - 2.0 * p.dr2 * r.abs()),
            ],
        ];
        let inertia = p.inertia();
        for (k, entries) in rows.iter().enumerate() {
            for &(j, value) in *entries {
                set(5 + k, j, value / inertia[k]);
            }
        }
        b[5 * 3] = 1.0 / p.m11;
        b[8 * 3 + 1] = 1.0 / p.m55;
        b[9 * 3 + 2] = 1.0 / p.m66;
    }

    /// Surge thrust that holds `speed` against the surge damping.
    fn trim_guess(&self, speed: f64) -> (Vec<f64>, Vec<f64>) {
        let mut x = vec![0.0; 10];
        x[5] = speed;
        let tau_u = self.d11 * speed + self.du2 * speed * speed;
        (x, vec![tau_u, 0.0, 0.0])
    }
}

/// The actuator commands of REMUS 100, its inputs here.
pub const REMUS100_INPUTS: [&str; 3] = crate::columns::names(crate::columns::REMUS100_INPUTS);

impl LinearModel for Remus100 {
    fn state_names(&self) -> &'static [&'static str] {
        &Remus100State::FIELDS
    }

    fn input_names(&self) -> &'static [&'static str] {
        &REMUS100_INPUTS
    }

    /// The twelve rigid-body states (the actuator states are not measured).
    fn outputs(&self) -> usize {
        12
    }

    fn derivatives(&self, x: &[f64], u: &[f64], dx: &mut [f64]) {
        let state = Remus100State::from_array(&core::array::from_fn(|i| x[i]));
        let d = self.state_derivative(&state, &[u[0], u[1], u[2]], &WaterCurrent::default());
        dx.copy_from_slice(&d.to_array());
    }

    /// Straight at `speed` with the fins centred and the propeller speed
    /// that balances the surge force there (found by bisection on
    /// (0, rpm_limit]: u̇ grows with n).
    fn trim_guess(&self, speed: f64) -> (Vec<f64>, Vec<f64>) {
        let mut x = vec![0.0; 15];
        x[6] = speed;
        let mut dx = vec![0.0; 15];
        let mut surge = |n: f64| {
            x[14] = n;
            LinearModel::derivatives(self, &x, &[0.0, 0.0, n], &mut dx);
            dx[6]
        };
        let (mut lo, mut hi) = (0.0, self.params().rpm_limit);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if surge(mid) < 0.0 { lo = mid } else { hi = mid }
        }
        let n = 0.5 * (lo + hi);
        x[14] = n;
        (x, vec![0.0, 0.0, n])
    }
}
