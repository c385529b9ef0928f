//! Merging the stores of one plan (the shards of a job array) into one: every input is
//! checked before anything is written, the copy is one transaction (into a temporary
//! file renamed into place when the output is new), merging again changes nothing, and
//! the report names the shards that are missing or only partly run.

use crate::plan::Plan;
use crate::shard::Shard;
use crate::store::{MergeCount, Store, StoreError, shard_of};
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use thermofrac_analysis::files::{Partial, same_file};

/// One input of a merge.
#[derive(Debug, Clone, PartialEq)]
pub struct MergedInput {
    /// Its file.
    pub path: PathBuf,
    /// What was copied from it.
    pub count: MergeCount,
    /// The shard it holds, if it is one shard's store.
    pub shard: Option<Shard>,
    /// Samples of its shard (or of the plan) it holds, and how many there are.
    pub stored: (u64, u64),
}

/// What a merge did.
#[derive(Debug, Clone, PartialEq)]
pub struct MergeReport {
    /// Per input, in the order given.
    pub inputs: Vec<MergedInput>,
    /// Shards `I/N` of an array some of whose shards were given, that none was.
    pub missing: Vec<Shard>,
    /// Samples of the plan in the merged store, and how many the plan has.
    pub stored: (u64, u64),
}

impl MergeReport {
    /// Inputs holding only part of their shard.
    pub fn partial(&self) -> impl Iterator<Item = &MergedInput> {
        self.inputs.iter().filter(|i| i.stored.0 < i.stored.1)
    }
}

/// The plan's points by key, expanded once for every store a merge measures.
struct Coverage {
    replicas: u64,
    index: HashMap<String, u64>,
}

impl Coverage {
    fn new(plan: &Plan) -> Self {
        Self {
            replicas: plan.spec.samples,
            index: plan
                .points()
                .into_iter()
                .map(|p| (p.key, p.index as u64))
                .collect(),
        }
    }

    /// Samples of the plan in `store` that belong to `shard`, and how many the shard
    /// has.
    fn of(&self, store: &Store, shard: Shard) -> Result<(u64, u64), StoreError> {
        let replicas = self.replicas;
        let have = store
            .completed()?
            .iter()
            .filter(|(key, r)| {
                *r < replicas
                    && self
                        .index
                        .get(key.as_str())
                        .is_some_and(|&i| shard.contains(i * replicas + r))
            })
            .count() as u64;
        let want = self
            .index
            .values()
            .map(|&i| shard.samples_of(i, replicas))
            .sum();
        Ok((have, want))
    }
}

/// SQLite's companions of a store file, removed with a failed merge's new output.
const COMPANIONS: &[&str] = &["-wal", "-shm", "-journal"];

/// The input stores, opened and checked intact: none is `out`, none given twice.
fn open_inputs(out: &Path, inputs: &[PathBuf]) -> Result<Vec<Store>, StoreError> {
    let mismatch = |path: &Path, problem: String| StoreError::Mismatch {
        path: path.to_path_buf(),
        problem,
    };
    let mut sources = Vec::with_capacity(inputs.len());
    for (i, path) in inputs.iter().enumerate() {
        if same_file(path, out) {
            return Err(mismatch(path, "cannot merge a database into itself".into()));
        }
        if let Some(j) = inputs[..i].iter().position(|p| same_file(p, path)) {
            return Err(mismatch(
                path,
                format!("given twice (as input {} and {})", j + 1, i + 1),
            ));
        }
        let source = Store::open(path)?;
        source.check_intact()?;
        sources.push(source);
    }
    Ok(sources)
}

/// The shards of each job array the inputs come from that no input holds.
fn missing_shards(inputs: &[MergedInput]) -> Vec<Shard> {
    let mut arrays: BTreeMap<u64, Vec<u64>> = BTreeMap::new();
    for shard in inputs.iter().filter_map(|i| i.shard) {
        arrays.entry(shard.count).or_default().push(shard.index);
    }
    arrays
        .into_iter()
        .flat_map(|(count, given)| {
            (1..=count)
                .filter(move |i| !given.contains(i))
                .map(move |index| Shard { index, count })
        })
        .collect()
}

/// Merges `inputs` (stores of one plan) into `out`, created when missing. Refuses,
/// writing nothing, when an input is missing, not a store, damaged, `out` itself
/// (under any path or link), given twice, of another plan, or disagrees with another
/// on a sample's results.
pub fn merge(out: &Path, inputs: &[PathBuf]) -> Result<MergeReport, StoreError> {
    let mismatch = |path: &Path, problem: String| StoreError::Mismatch {
        path: path.to_path_buf(),
        problem,
    };
    let Some(first) = inputs.first() else {
        return Err(mismatch(out, "no stores to merge into it".into()));
    };
    let sources = open_inputs(out, inputs)?;
    let canonical = sources[0].canonical()?;
    let other_plan = |path: &Path| {
        mismatch(
            path,
            format!(
                "its plan differs from the plan of {}; refusing to merge (nothing was written)",
                first.display()
            ),
        )
    };
    for (path, source) in inputs.iter().zip(&sources).skip(1) {
        if source.canonical()? != canonical {
            return Err(other_plan(path));
        }
    }
    let plan = sources[0].plan()?;
    let coverage = Coverage::new(&plan);
    let exists = std::fs::metadata(out).is_ok_and(|m| m.len() > 0);
    let mut report = MergeReport {
        inputs: Vec::new(),
        missing: Vec::new(),
        stored: (0, 0),
    };
    for (path, source) in inputs.iter().zip(&sources) {
        let shard = shard_of(&source.runs()?);
        report.inputs.push(MergedInput {
            path: path.clone(),
            count: MergeCount {
                added: 0,
                duplicates: 0,
            },
            shard,
            stored: coverage.of(source, shard.unwrap_or(Shard::ALL))?,
        });
    }
    report.missing = missing_shards(&report.inputs);
    let counts = if exists {
        let mut store = Store::open(out)?;
        if store.canonical()? != canonical {
            return Err(other_plan(out));
        }
        store.check_intact()?;
        store.prepare_for_writing()?;
        let counts = store.absorb(&sources)?;
        report.stored = coverage.of(&store, Shard::ALL)?;
        counts
    } else {
        // A new output is written under a temporary name and renamed into place, so
        // a failure (or a kill) leaves no half-merged file under its name.
        let inputs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
        let partial = Partial::new(out, &inputs, COMPANIONS)?;
        let mut store = Store::for_plan(partial.path(), &plan, false)?;
        let counts = store.absorb(&sources)?;
        report.stored = coverage.of(&store, Shard::ALL)?;
        store.close()?;
        partial.commit()?;
        counts
    };
    for (input, count) in report.inputs.iter_mut().zip(counts) {
        input.count = count;
    }
    Ok(report)
}
