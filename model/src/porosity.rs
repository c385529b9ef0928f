//! Porosity: the springs absent before loading.

use crate::geometry::SpringId;
use rand::Rng;
use thiserror::Error;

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

/// `n_a = round(Φ N)`, ties rounded half away from zero (MODEL.md).
pub fn absent_count(spring_count: usize, porosity: f64) -> Result<usize, PorosityError> {
    check_porosity(porosity)?;
    Ok((porosity * spring_count as f64).round() as usize)
}

/// Draws exactly `round(Φ N)` of the `N` springs uniformly without replacement;
/// returned sorted by id.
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
    fn draws_distinct_springs() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let absent = draw_absent(5050, 0.3, &mut rng).unwrap();
        assert_eq!(absent.len(), 1515);
        assert!(absent.windows(2).all(|w| w[0] < w[1]));
        assert!(*absent.last().unwrap() < 5050);
    }
}
