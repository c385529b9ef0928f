//! Fits of the lifetime laws to lifetimes (simulated or measured):
//!
//! - eq. (3) (eq. (1) of the model): `ln τ = ln τ0 + g(Φ) x`, `x = (F_c − F0)²/(2E k_BT)`,
//!   `g(Φ) = γ(χΦ + 1)`, fitted as `ln τ = a + b x + c Φ x` with `γ = b`, `χ = c/b`,
//!   under `γ ≥ 0` and `g(Φ) ≥ 0` over the data's porosities; with a single porosity,
//!   `ln τ = ln τ0 + g x` with `g ≥ 0`;
//! - Pomeau's eq. (2): `ln τ = ln τ0' + Γ³ z`, `z = E²/(k_BT F0⁴)`, under `Γ ≥ 0`.
//!
//! Both are least squares on `ln τ` (one row per observation) solved as QPs
//! ([`crate::lsq`]), with standard errors, residuals, AIC and BIC, and the derived
//! quantities of the paper's Section 5.

use crate::lsq::{ConstrainedFit, Constraint, LsqError, constrained_least_squares};
use nalgebra::DMatrix;
use serde::Serialize;
use thermofrac_model::parameters::reduced_load;

/// Units of a dataset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Units {
    /// SI: stresses and moduli in Pa, `k_BT` in J, lifetimes in s.
    Si,
    /// The model's: `E0 = f_c = 1`, `k_BT` as the noise variance, lifetimes in steps.
    Model,
}

/// One lifetime with everything the laws need.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Observation {
    /// Porosity Φ.
    pub porosity: f64,
    /// Applied stress (per-column force) `F0`.
    pub stress: f64,
    /// `k_BT`.
    pub kt: f64,
    /// Lifetime `τ` (may be `+∞` where only its logarithm fits in an `f64`).
    pub lifetime: f64,
    /// `ln τ`, what the laws are fitted to.
    pub log_lifetime: f64,
    /// Strength `F_c`.
    pub strength: f64,
    /// Young modulus `E`.
    pub modulus: f64,
}

impl Observation {
    /// `x = (F_c − F0)²/(2E k_BT)`.
    pub fn x(&self) -> f64 {
        reduced_load(self.strength, self.modulus, self.kt, self.stress)
    }

    /// `z = E²/(k_BT F0⁴)`, so Pomeau's exponent is `Γ³ z`.
    pub fn z(&self) -> f64 {
        self.modulus.powi(2) / (self.kt * self.stress.powi(4))
    }
}

/// A fitted parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Parameter {
    /// Name (`ln_tau0`, `gamma`, `chi`, `g`, `Gamma`).
    pub name: &'static str,
    /// Estimate.
    pub value: f64,
    /// Standard error (0 when held at a bound).
    pub stderr: f64,
    /// Held at its physical bound by the constraint.
    pub at_bound: bool,
    /// Unit.
    pub unit: String,
}

/// One model fitted.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelFit {
    /// `eq. (3)`, `eq. (1)` or `eq. (2)`.
    pub model: &'static str,
    /// The law, in words.
    pub law: &'static str,
    /// Parameters.
    pub parameters: Vec<Parameter>,
    /// `ln τ − fitted ln τ` per observation.
    pub residuals: Vec<f64>,
    /// Residual sum of squares of `ln τ`.
    pub rss: f64,
    /// Observations.
    pub n: usize,
    /// Parameters not held at a bound, plus one for the residual variance.
    pub k: usize,
    /// Akaike information criterion (Gaussian residuals).
    pub aic: f64,
    /// Bayesian information criterion.
    pub bic: f64,
}

impl ModelFit {
    /// The parameter called `name`.
    pub fn parameter(&self, name: &str) -> Option<&Parameter> {
        self.parameters.iter().find(|p| p.name == name)
    }
}

/// The slope `g` fitted at one porosity alone (`ln τ = a_Φ + g x`): the inset of Fig. 6.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PorositySlope {
    /// Porosity.
    pub porosity: f64,
    /// Observations at it.
    pub n: usize,
    /// Slope `g`.
    pub g: f64,
    /// Its standard error (NaN with fewer than 3 observations).
    pub stderr: f64,
    /// Intercept `ln τ0` at this porosity.
    pub ln_tau0: f64,
}

/// The activation volume `V = g(Φ)` of eq. (3) at one porosity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Activation {
    /// Porosity.
    pub porosity: f64,
    /// `g(Φ)` (m³ in SI).
    pub volume: f64,
    /// Its standard error.
    pub volume_stderr: f64,
    /// `V^{1/3}` (m in SI).
    pub length: f64,
}

/// Pomeau's activation energy `U = Γ³E²/F0⁴` over the data, against `k_BT`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PomeauEnergy {
    /// Smallest `U` over the observations.
    pub min: f64,
    /// Largest `U`.
    pub max: f64,
    /// Smallest `U / k_BT`.
    pub min_over_kt: f64,
    /// Largest `U / k_BT`.
    pub max_over_kt: f64,
}

/// Both models fitted to one dataset, with the derived quantities.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LifetimeFits {
    /// Units of the data.
    pub units: Units,
    /// Eq. (3) (or eq. (1) at a single porosity).
    pub activated: ModelFit,
    /// Pomeau's eq. (2).
    pub pomeau: ModelFit,
    /// `AIC(eq. 2) − AIC(eq. 3)`: positive when eq. (3) is preferred.
    pub delta_aic: f64,
    /// `BIC(eq. 2) − BIC(eq. 3)`.
    pub delta_bic: f64,
    /// `g` fitted at each porosity alone.
    pub slopes: Vec<PorositySlope>,
    /// Activation volume and length per porosity, from eq. (3).
    pub activation: Vec<Activation>,
    /// Pomeau's activation energy.
    pub pomeau_energy: PomeauEnergy,
}

/// A regressor of the fits that an observation makes unusable: the observation, the
/// input that makes it so, and what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignProblem {
    /// The observation's index.
    pub index: usize,
    /// The input at fault: `kt`, `modulus`, `strength` (`F_c − F0`), `stress` or
    /// `lifetime` (`ln τ`).
    pub input: &'static str,
    /// Its value.
    pub value: f64,
    /// What is wrong with it, in words that follow the input and its value (`makes x =
    /// …`).
    pub problem: String,
}

/// Most a regressor may vary over the observations (largest over smallest magnitude):
/// the fits scale each column to unit largest magnitude, and beyond this the other rows'
/// values vanish against the solver's tolerances (clarabel reports a numerical error, or
/// the columns of eq. (3) become collinear).
const MOST_RANGE: f64 = 1e12;

/// An input of a regressor: its name, its value and its exponent in the regressor.
type Input = (&'static str, fn(&Observation) -> f64, f64);

/// One regressor: its formula and the inputs it is made of.
struct Regressor {
    formula: &'static str,
    value: fn(&Observation) -> f64,
    inputs: [Input; 3],
}

const REGRESSORS: [Regressor; 2] = [
    Regressor {
        formula: "x = (F_c − F0)²/(2E k_BT)",
        value: Observation::x,
        inputs: [
            ("kt", |o| o.kt, -1.0),
            ("modulus", |o| o.modulus, -1.0),
            ("strength", |o| o.strength - o.stress, 2.0),
        ],
    },
    Regressor {
        formula: "z = E²/(k_BT F0⁴)",
        value: Observation::z,
        inputs: [
            ("modulus", |o| o.modulus, 2.0),
            ("kt", |o| o.kt, -1.0),
            ("stress", |o| o.stress, -4.0),
        ],
    },
];

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    match values.len() {
        0 => 0.0,
        n if n % 2 == 1 => values[n / 2],
        n => 0.5 * (values[n / 2 - 1] + values[n / 2]),
    }
}

/// Checks the fits' problem before it is solved, as the fits scale it: every `ln τ` and
/// every regressor (`x` of eq. (1)/(3), `z` of eq. (2)) finite and non-zero, and each
/// regressor within a factor 10¹² over the observations. A problem names the
/// observation and the input (of its regressor) that strays furthest.
pub fn check_design(obs: &[Observation]) -> Result<(), DesignProblem> {
    if let Some(index) = obs.iter().position(|o| !o.log_lifetime.is_finite()) {
        return Err(DesignProblem {
            index,
            input: "lifetime",
            value: obs[index].log_lifetime,
            problem: "is not a finite number: a fit cannot use it".into(),
        });
    }
    for r in &REGRESSORS {
        if let Some(problem) = regressor_problem(obs, r) {
            return Err(problem);
        }
    }
    Ok(())
}

/// `ln |v|`, the scale on which a regressor's values are compared.
fn ln_abs(v: f64) -> f64 {
    v.abs().ln()
}

/// The problem regressor `r` has over the observations, if any.
fn regressor_problem(obs: &[Observation], r: &Regressor) -> Option<DesignProblem> {
    let values: Vec<f64> = obs.iter().map(r.value).collect();
    let (index, relative) = row_at_fault(&values)?;
    let (input, value) = straying_input(obs, r, index, relative);
    Some(DesignProblem {
        index,
        input,
        value,
        problem: design_words(r, &values, index, relative),
    })
}

/// The row at fault among a regressor's `values`, and whether it is at fault relative
/// to the others: a non-finite or vanishing value, else (when the range is too wide)
/// the row furthest from the median in log scale; `None` when every value is usable.
fn row_at_fault(values: &[f64]) -> Option<(usize, bool)> {
    let usable = |v: f64| v.is_finite() && v != 0.0;
    if let Some(i) = values.iter().position(|&v| !usable(v)) {
        return Some((i, false));
    }
    let mid = median(values.iter().map(|&v| ln_abs(v)).collect());
    let (lo, hi) = values.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
        (lo.min(v.abs()), hi.max(v.abs()))
    });
    if hi <= MOST_RANGE * lo {
        return None;
    }
    let far = (0..values.len())
        .max_by(|&a, &b| {
            let d = |i: usize| (ln_abs(values[i]) - mid).abs();
            d(a).total_cmp(&d(b))
                .then(values[a].abs().total_cmp(&values[b].abs()))
        })
        .unwrap_or(0);
    Some((far, true))
}

/// The input of regressor `r` at observation `index` that strays furthest, and its
/// value: from the other rows' median (`relative`: a range too wide), or from 1 (a value
/// out of range).
fn straying_input(
    obs: &[Observation],
    r: &Regressor,
    index: usize,
    relative: bool,
) -> (&'static str, f64) {
    let o = &obs[index];
    r.inputs
        .iter()
        .map(|&(name, of, power)| {
            let at = if relative {
                median(obs.iter().map(|p| ln_abs(of(p))).collect())
            } else {
                0.0
            };
            let stray = (power * (ln_abs(of(o)) - at)).abs();
            (
                name,
                of(o),
                if stray.is_nan() { f64::INFINITY } else { stray },
            )
        })
        .max_by(|a, b| a.2.total_cmp(&b.2))
        .map(|(name, v, _)| (name, v))
        .unwrap_or(("kt", o.kt))
}

/// What is wrong with regressor `r`'s value at row `index` of `values`: too far from
/// the others (`relative`), or unusable itself.
fn design_words(r: &Regressor, values: &[f64], index: usize, relative: bool) -> String {
    let value = values[index];
    let shown = if value.is_finite() && value != 0.0 {
        format!("{value:.4e}")
    } else {
        value.to_string()
    };
    if !relative {
        return format!(
            "makes {} = {shown}, which a fit cannot use (it must be a \
             finite number above 0)",
            r.formula
        );
    }
    let (lo, hi) = values
        .iter()
        .enumerate()
        .filter(|&(i, _)| i != index)
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), (_, v)| {
            (lo.min(v.abs()), hi.max(v.abs()))
        });
    let ratio = if value.abs() > hi {
        value.abs() / lo
    } else {
        hi / value.abs()
    };
    format!(
        "makes {} = {shown}, {ratio:.1e} times {} of the other rows: \
         the fit, which scales each regressor to its largest value, cannot resolve \
         them (at most a factor {MOST_RANGE:e})",
        r.formula,
        if value.abs() > hi {
            "the smallest"
        } else {
            "smaller than the largest"
        },
    )
}

/// Distinct porosities, ascending.
pub fn porosities(obs: &[Observation]) -> Vec<f64> {
    let mut p: Vec<f64> = obs.iter().map(|o| o.porosity).collect();
    p.sort_by(f64::total_cmp);
    p.dedup();
    p
}

fn information(n: usize, k: usize, rss: f64) -> (f64, f64) {
    let nf = n as f64;
    let log_likelihood = -0.5 * nf * ((2.0 * std::f64::consts::PI * rss / nf).ln() + 1.0);
    (
        2.0 * k as f64 - 2.0 * log_likelihood,
        k as f64 * nf.ln() - 2.0 * log_likelihood,
    )
}

fn model_fit(
    model: &'static str,
    law: &'static str,
    fit: &ConstrainedFit,
    parameters: Vec<Parameter>,
) -> ModelFit {
    let n = fit.residuals.len();
    let k = fit.free_parameters() + 1;
    let (aic, bic) = information(n, k, fit.rss);
    ModelFit {
        model,
        law,
        parameters,
        residuals: fit.residuals.clone(),
        rss: fit.rss,
        n,
        k,
        aic,
        bic,
    }
}

/// Units of the parameters.
struct UnitNames {
    volume: &'static str,
    surface_energy: &'static str,
    log_time: &'static str,
}

fn unit_names(units: Units) -> UnitNames {
    match units {
        Units::Si => UnitNames {
            volume: "m^3",
            surface_energy: "J/m^2",
            log_time: "ln s",
        },
        Units::Model => UnitNames {
            volume: "1",
            surface_energy: "1",
            log_time: "ln steps",
        },
    }
}

/// The fitted intercept `ln τ0` (column 0).
fn intercept(fit: &ConstrainedFit, u: &UnitNames) -> Parameter {
    Parameter {
        name: "ln_tau0",
        value: fit.estimate[0],
        stderr: fit.stderr(0),
        at_bound: false,
        unit: u.log_time.into(),
    }
}

/// The fitted coefficient 1 (a slope, bounded below by constraint 0) as `name`.
fn slope(name: &'static str, fit: &ConstrainedFit, unit: &str) -> Parameter {
    Parameter {
        name,
        value: fit.estimate[1],
        stderr: fit.stderr(1),
        at_bound: fit.active.contains(&0),
        unit: unit.into(),
    }
}

/// The design `[1, f(o)]` of a straight line in `f`.
fn line_design<'a>(
    obs: impl ExactSizeIterator<Item = &'a Observation>,
    f: impl Fn(&Observation) -> f64,
) -> DMatrix<f64> {
    let column: Vec<f64> = obs.map(f).collect();
    DMatrix::from_fn(column.len(), 2, |i, j| if j == 0 { 1.0 } else { column[i] })
}

/// Eq. (3) with `≥ 2` porosities, eq. (1) with one.
fn fit_activated(
    obs: &[Observation],
    units: Units,
) -> Result<(ModelFit, Vec<Activation>), LsqError> {
    let phis = porosities(obs);
    let y: Vec<f64> = obs.iter().map(|o| o.log_lifetime).collect();
    let u = unit_names(units);
    if phis.len() < 2 {
        let x = line_design(obs.iter(), Observation::x);
        let fit = constrained_least_squares(&x, &y, &[Constraint::lower_bound(2, 1, 0.0)])?;
        let g = fit.estimate[1];
        let parameters = vec![intercept(&fit, &u), slope("g", &fit, u.volume)];
        let activation = vec![Activation {
            porosity: phis[0],
            volume: g,
            volume_stderr: fit.stderr(1),
            length: g.cbrt(),
        }];
        return Ok((
            model_fit("eq. (1)", "ln τ = ln τ0 + g x", &fit, parameters),
            activation,
        ));
    }
    let x = DMatrix::from_fn(obs.len(), 3, |i, j| match j {
        0 => 1.0,
        1 => obs[i].x(),
        _ => obs[i].porosity * obs[i].x(),
    });
    let (lo, hi) = (phis[0], phis[phis.len() - 1]);
    let constraints = [
        Constraint::lower_bound(3, 1, 0.0),
        Constraint {
            coefficients: vec![0.0, 1.0, lo],
            bound: 0.0,
        },
        Constraint {
            coefficients: vec![0.0, 1.0, hi],
            bound: 0.0,
        },
    ];
    let fit = constrained_least_squares(&x, &y, &constraints)?;
    let (b, c) = (fit.estimate[1], fit.estimate[2]);
    let cov = &fit.covariance;
    let chi = c / b;
    // Delta method for χ = c / b.
    let chi_var =
        cov[(2, 2)] / (b * b) + c * c * cov[(1, 1)] / b.powi(4) - 2.0 * c * cov[(1, 2)] / b.powi(3);
    let parameters = vec![
        intercept(&fit, &u),
        slope("gamma", &fit, u.volume),
        Parameter {
            name: "chi",
            value: chi,
            stderr: chi_var.max(0.0).sqrt(),
            at_bound: fit.active.iter().any(|&i| i > 0),
            unit: "1".into(),
        },
    ];
    let activation = phis
        .iter()
        .map(|&phi| {
            let volume = b + c * phi;
            let var = cov[(1, 1)] + phi * phi * cov[(2, 2)] + 2.0 * phi * cov[(1, 2)];
            Activation {
                porosity: phi,
                volume,
                volume_stderr: var.max(0.0).sqrt(),
                length: volume.cbrt(),
            }
        })
        .collect();
    Ok((
        model_fit("eq. (3)", "ln τ = ln τ0 + γ(χΦ + 1) x", &fit, parameters),
        activation,
    ))
}

/// Pomeau's eq. (2).
fn fit_pomeau(obs: &[Observation], units: Units) -> Result<(ModelFit, PomeauEnergy), LsqError> {
    let y: Vec<f64> = obs.iter().map(|o| o.log_lifetime).collect();
    let x = line_design(obs.iter(), Observation::z);
    let fit = constrained_least_squares(&x, &y, &[Constraint::lower_bound(2, 1, 0.0)])?;
    let cube = fit.estimate[1];
    let gamma = cube.cbrt();
    // Delta method: σ_Γ = σ_{Γ³} / (3 Γ²).
    let gamma_err = if gamma > 0.0 {
        fit.stderr(1) / (3.0 * gamma * gamma)
    } else {
        0.0
    };
    let u = unit_names(units);
    let parameters = vec![
        intercept(&fit, &u),
        Parameter {
            name: "Gamma",
            value: gamma,
            stderr: gamma_err,
            at_bound: fit.active.contains(&0),
            unit: u.surface_energy.into(),
        },
    ];
    let energies: Vec<(f64, f64)> = obs
        .iter()
        .map(|o| {
            let energy = cube * o.modulus.powi(2) / o.stress.powi(4);
            (energy, energy / o.kt)
        })
        .collect();
    let fold = |f: fn(f64, f64) -> f64, start: f64, pick: fn(&(f64, f64)) -> f64| {
        energies.iter().map(pick).fold(start, f)
    };
    let energy = PomeauEnergy {
        min: fold(f64::min, f64::INFINITY, |e| e.0),
        max: fold(f64::max, f64::NEG_INFINITY, |e| e.0),
        min_over_kt: fold(f64::min, f64::INFINITY, |e| e.1),
        max_over_kt: fold(f64::max, f64::NEG_INFINITY, |e| e.1),
    };
    Ok((
        model_fit(
            "eq. (2)",
            "ln τ = ln τ0' + Γ³E²/(k_BT F0⁴)",
            &fit,
            parameters,
        ),
        energy,
    ))
}

/// `g` at each porosity alone (unconstrained ordinary least squares).
fn slopes(obs: &[Observation]) -> Vec<PorositySlope> {
    porosities(obs)
        .into_iter()
        .filter_map(|phi| {
            let at: Vec<&Observation> = obs.iter().filter(|o| o.porosity == phi).collect();
            let x = line_design(at.iter().copied(), Observation::x);
            let y: Vec<f64> = at.iter().map(|o| o.log_lifetime).collect();
            let fit = constrained_least_squares(&x, &y, &[]).ok()?;
            Some(PorositySlope {
                porosity: phi,
                n: at.len(),
                g: fit.estimate[1],
                stderr: if at.len() > 2 {
                    fit.stderr(1)
                } else {
                    f64::NAN
                },
                ln_tau0: fit.estimate[0],
            })
        })
        .collect()
}

/// Fits eq. (3) (or (1)) and eq. (2) to the observations.
pub fn fit_lifetimes(obs: &[Observation], units: Units) -> Result<LifetimeFits, LsqError> {
    let (activated, activation) = fit_activated(obs, units)?;
    let (pomeau, pomeau_energy) = fit_pomeau(obs, units)?;
    Ok(LifetimeFits {
        units,
        delta_aic: pomeau.aic - activated.aic,
        delta_bic: pomeau.bic - activated.bic,
        activated,
        pomeau,
        slopes: slopes(obs),
        activation,
        pomeau_energy,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};

    /// Model-unit observations over three porosities and eight loads per porosity,
    /// `ln τ` from `law` plus Gaussian noise of standard deviation `sigma`.
    fn synthetic(seed: u64, sigma: f64, law: impl Fn(&Observation) -> f64) -> Vec<Observation> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let noise = Normal::new(0.0, sigma).unwrap();
        let mut obs = Vec::new();
        for phi in [0.05, 0.15, 0.25] {
            for i in 0..8 {
                let mut o = Observation {
                    porosity: phi,
                    stress: 0.2 + 0.05 * i as f64,
                    kt: 0.01,
                    lifetime: 1.0,
                    log_lifetime: 0.0,
                    strength: 0.8 * (-2.0 * phi).exp(),
                    modulus: 1.0 - 2.0 * phi,
                };
                o.log_lifetime = law(&o) + noise.sample(&mut rng);
                o.lifetime = o.log_lifetime.exp();
                obs.push(o);
            }
        }
        obs
    }

    /// Every estimate within 3.5 standard errors of the truth, over 10 seeds, and about
    /// 68% within one. With Gaussian noise the estimates are unbiased and the errors
    /// exact up to the t distribution (21 degrees of freedom): |t| > 3.5 has probability
    /// 0.002 per estimate; the one-σ fraction of 30 estimates is 0.68 ± 0.085, so
    /// [0.45, 0.9] is a ±2.7σ band.
    fn check_recovery(truth: &[(&str, f64)], fit: impl Fn(u64) -> ModelFit) {
        let mut within_one = 0;
        let mut total = 0;
        for seed in 0..10 {
            let f = fit(seed);
            for &(name, value) in truth {
                let p = f.parameter(name).unwrap();
                let z = (p.value - value) / p.stderr;
                assert!(
                    z.abs() < 3.5,
                    "seed {seed}: {name} = {} ± {} vs {value}",
                    p.value,
                    p.stderr
                );
                within_one += usize::from(z.abs() < 1.0);
                total += 1;
            }
        }
        let fraction = within_one as f64 / total as f64;
        assert!((0.45..=0.9).contains(&fraction), "{fraction}");
    }

    #[test]
    fn eq3_recovers_its_parameters() {
        let (ln_tau0, gamma, chi) = (2.0, 0.75, 6.0);
        let law = |o: &Observation| ln_tau0 + gamma * (chi * o.porosity + 1.0) * o.x();
        check_recovery(
            &[("ln_tau0", ln_tau0), ("gamma", gamma), ("chi", chi)],
            |seed| {
                fit_lifetimes(&synthetic(seed, 0.3, law), Units::Model)
                    .unwrap()
                    .activated
            },
        );
    }

    #[test]
    fn pomeau_recovers_its_parameters() {
        let (ln_tau0, cube) = (1.0, 0.002_f64);
        let law = |o: &Observation| ln_tau0 + cube * o.z();
        check_recovery(&[("ln_tau0", ln_tau0), ("Gamma", cube.cbrt())], |seed| {
            fit_lifetimes(&synthetic(seed, 0.3, law), Units::Model)
                .unwrap()
                .pomeau
        });
    }

    #[test]
    fn the_true_model_wins_on_aic() {
        let eq3 = |o: &Observation| 2.0 + 0.75 * (6.0 * o.porosity + 1.0) * o.x();
        let fits = fit_lifetimes(&synthetic(1, 0.3, eq3), Units::Model).unwrap();
        assert!(fits.delta_aic > 10.0, "{}", fits.delta_aic);
        let pomeau = |o: &Observation| 1.0 + 0.002 * o.z();
        let fits = fit_lifetimes(&synthetic(1, 0.3, pomeau), Units::Model).unwrap();
        assert!(fits.delta_aic < -10.0, "{}", fits.delta_aic);
    }

    #[test]
    fn binding_constraints_are_honoured_exactly() {
        // Lifetimes that fall with x: the best g ≥ 0 is exactly 0; Pomeau's Γ too when
        // lifetimes fall with z.
        let falling = |o: &Observation| 5.0 - 0.5 * o.x() - 0.001 * o.z();
        let fits = fit_lifetimes(&synthetic(3, 0.1, falling), Units::Model).unwrap();
        let gamma = fits.activated.parameter("gamma").unwrap();
        assert_eq!(gamma.value, 0.0);
        assert!(gamma.at_bound);
        let big_gamma = fits.pomeau.parameter("Gamma").unwrap();
        assert_eq!(big_gamma.value, 0.0);
        assert!(big_gamma.at_bound);
        for a in &fits.activation {
            assert!(a.volume >= 0.0);
        }
    }

    #[test]
    fn one_porosity_fits_eq1() {
        let obs: Vec<Observation> = synthetic(4, 0.2, |o| 1.0 + 3.0 * o.x())
            .into_iter()
            .filter(|o| o.porosity == 0.15)
            .collect();
        let fits = fit_lifetimes(&obs, Units::Model).unwrap();
        assert_eq!(fits.activated.model, "eq. (1)");
        let g = fits.activated.parameter("g").unwrap();
        assert!((g.value - 3.0).abs() < 3.5 * g.stderr);
        assert_eq!(fits.slopes.len(), 1);
        assert!((fits.slopes[0].g - g.value).abs() < 1e-9);
    }
}
