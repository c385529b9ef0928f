//! Porosity: the springs absent before loading.

use crate::geometry::{Lattice, SpringId, Terminal};
use rand::Rng;
use thiserror::Error;

/// Which springs porosity may remove — a reading of the paper, which does not say
/// (docs/src/model.md, "Readings of the paper").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum PoreSites {
    /// Any spring, bar springs included: `round(Φ N)` of all `N` (the default, docs/src/model.md).
    #[default]
    All,
    /// Only springs between two free nodes: `round(Φ N_int)` of the `N_int` interior
    /// springs; no bar spring is ever absent.
    Interior,
}

crate::named_enum!(PoreSites {
    All => "all",
    Interior => "interior",
});

/// The springs porosity may remove, ascending (`None`: every spring).
pub fn pore_candidates(lattice: &Lattice, sites: PoreSites) -> Option<Vec<SpringId>> {
    match sites {
        PoreSites::All => None,
        PoreSites::Interior => Some(
            lattice
                .springs()
                .iter()
                .enumerate()
                .filter(|(_, s)| {
                    matches!(s.lower, Terminal::Node(_)) && matches!(s.upper, Terminal::Node(_))
                })
                .map(|(id, _)| id)
                .collect(),
        ),
    }
}

/// A porosity outside `[0, 1)`.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("porosity {0} is outside [0, 1)")]
pub struct PorosityError(pub f64);

/// Checks `0 ≤ Φ < 1` (NaN rejected).
pub fn check_porosity(porosity: f64) -> Result<f64, PorosityError> {
    if (0.0..1.0).contains(&porosity) {
        Ok(porosity)
    } else {
        Err(PorosityError(porosity))
    }
}

/// `n_a = round(Φ N)`, ties rounded half away from zero (docs/src/model.md).
pub fn absent_count(spring_count: usize, porosity: f64) -> Result<usize, PorosityError> {
    check_porosity(porosity)?;
    Ok((porosity * spring_count as f64).round() as usize)
}

/// Draws exactly `round(Φ N)` of the `N` springs uniformly without replacement;
/// returned sorted by id. With `candidates`, draws `round(Φ n)` of those `n` springs
/// instead (the ids map through the list).
pub fn draw_absent<R: Rng + ?Sized>(
    spring_count: usize,
    porosity: f64,
    rng: &mut R,
) -> Result<Vec<SpringId>, PorosityError> {
    let count = absent_count(spring_count, porosity)?;
    let mut absent = rand::seq::index::sample(rng, spring_count, count).into_vec();
    absent.sort_unstable();
    Ok(absent)
}

/// [`draw_absent`] among `candidates` (ascending spring ids) when given, else among all
/// `spring_count` springs.
pub fn draw_absent_among<R: Rng + ?Sized>(
    spring_count: usize,
    candidates: Option<&[SpringId]>,
    porosity: f64,
    rng: &mut R,
) -> Result<Vec<SpringId>, PorosityError> {
    match candidates {
        None => draw_absent(spring_count, porosity, rng),
        Some(list) => Ok(draw_absent(list.len(), porosity, rng)?
            .into_iter()
            .map(|i| list[i])
            .collect()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn count_rounds_half_away_from_zero() {
        // L = 50 periodic: N = 50·51 + 50·50 = 5050, Φ = 0.05 → 252.5 → 253.
        assert_eq!(absent_count(5050, 0.05).unwrap(), 253);
        assert_eq!(absent_count(10, 0.0).unwrap(), 0);
        assert!(absent_count(10, 1.0).is_err());
        assert!(absent_count(10, -0.1).is_err());
        assert!(absent_count(10, f64::NAN).is_err());
    }

    #[test]
    fn interior_pores_never_remove_a_bar_spring() {
        use crate::geometry::LateralBoundary;
        let lattice = Lattice::square(12, 10, LateralBoundary::Periodic).unwrap();
        let interior = pore_candidates(&lattice, PoreSites::Interior).unwrap();
        // 12 columns of 11 vertical springs, 2 of them bar springs; 10 rows of 12.
        assert_eq!(interior.len(), 12 * 9 + 10 * 12);
        assert!(pore_candidates(&lattice, PoreSites::All).is_none());
        let is_bar = |id: SpringId| {
            let s = lattice.spring(id);
            !(matches!(s.lower, Terminal::Node(_)) && matches!(s.upper, Terminal::Node(_)))
        };
        for seed in 0..50 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let absent =
                draw_absent_among(lattice.spring_count(), Some(&interior), 0.5, &mut rng).unwrap();
            // round(0.5 · 228) of the interior springs, none of them a bar spring.
            assert_eq!(absent.len(), 114);
            assert!(absent.windows(2).all(|w| w[0] < w[1]));
            assert!(absent.iter().all(|&id| !is_bar(id)));
        }
        // Drawn from all springs, half of them include bar springs.
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let all = draw_absent_among(lattice.spring_count(), None, 0.5, &mut rng).unwrap();
        assert!(all.iter().any(|&id| is_bar(id)));
    }

    #[test]
    fn draws_distinct_springs() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let absent = draw_absent(5050, 0.3, &mut rng).unwrap();
        assert_eq!(absent.len(), 1515);
        assert!(absent.windows(2).all(|w| w[0] < w[1]));
        assert!(*absent.last().unwrap() < 5050);
    }
}
