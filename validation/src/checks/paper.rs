//! The paper's numbers: its law `g = γ(χΦ + 1)` and the porosities and temperatures of
//! its Figs. 2 and 3. The lowest module of the checks: it imports nothing.

/// The paper's law `g = γ(χΦ + 1)`.
pub(crate) const PAPER_GAMMA: f64 = 0.75;
pub(crate) const PAPER_CHI: f64 = 27.6;
/// Fig. 2: Φ = 10% at these temperatures.
pub(crate) const FIG2_KT: [f64; 5] = [0.001, 0.002, 0.005, 0.01, 0.02];
/// Fig. 3: these porosities…
pub(crate) const FIG3_POROSITY: [f64; 4] = [0.05, 0.10, 0.20, 0.28];
/// … at these temperatures (Fig. 3b).
pub(crate) const FIG3_KT: [f64; 4] = [0.001, 0.005, 0.01, 0.02];
