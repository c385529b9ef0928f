//! Shards: `N` deterministic slices of a plan's samples, so that `N` processes (the
//! tasks of a Slurm array) can run one plan into `N` stores that merge into the whole.

use std::fmt;

/// One of `N` deterministic slices of a plan's samples (`I/N`, `1 ≤ I ≤ N`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which slice, from 1.
    pub index: u64,
    /// Slices in all.
    pub count: u64,
}

impl Shard {
    /// Every sample.
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// Whether the sample at position `g` of the plan's order is in this shard
    /// (round robin, so every shard gets a share of every point).
    pub fn contains(self, g: u64) -> bool {
        g % self.count == self.index - 1
    }

    /// How many of the `replicas` samples of point `point` (by its index) are in this
    /// shard, counted without visiting them.
    pub fn samples_of(self, point: u64, replicas: u64) -> u64 {
        let (n, c) = (u128::from(self.count), u128::from(self.index - 1));
        let below = |x: u128| x / n + u128::from(x % n > c);
        let start = u128::from(point) * u128::from(replicas);
        (below(start + u128::from(replicas)) - below(start)) as u64
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if *self == Shard::ALL {
            write!(f, "all")
        } else {
            write!(f, "{}/{}", self.index, self.count)
        }
    }
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("'{s}' is not a shard: write I/N with 1 ≤ I ≤ N, e.g. 3/8");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let index: u64 = i.trim().parse().map_err(|_| bad())?;
        let count: u64 = n.trim().parse().map_err(|_| bad())?;
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_samples() {
        let shards: Vec<Shard> = (1..=3).map(|i| format!("{i}/3").parse().unwrap()).collect();
        for g in 0..30 {
            assert_eq!(shards.iter().filter(|s| s.contains(g)).count(), 1);
        }
        assert!("0/3".parse::<Shard>().is_err());
        assert!("4/3".parse::<Shard>().is_err());
        assert!("x".parse::<Shard>().is_err());
        assert!(Shard::ALL.contains(17));
        // The counted share of a point equals the visited one.
        for shard in &shards {
            for point in 0..5 {
                let visited = (0..7).filter(|r| shard.contains(point * 7 + r)).count() as u64;
                assert_eq!(shard.samples_of(point, 7), visited);
            }
        }
        assert_eq!(Shard::ALL.samples_of(3, u64::MAX), u64::MAX);
    }
}
