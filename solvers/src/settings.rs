//! The backends' tunables: one settings type per backend, with today's values as
//! defaults and a `validate` that refuses nonsense, gathered in [`BackendSettings`]
//! for [`BackendKind::create_with`].

use crate::BackendKind;
use crate::cg::CgSettings;
use crate::cholesky::CholeskySettings;
use crate::dense::DenseLuSettings;
use crate::multigrid::MultigridSettings;
use crate::setting_rules::SettingsError;

/// The settings of every backend, each backend reading its own.
/// `cholesky-refactor` has nothing to tune.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BackendSettings {
    /// `dense-lu`.
    pub dense_lu: DenseLuSettings,
    /// `cg`.
    pub cg: CgSettings,
    /// `cg-cholesky`.
    pub cg_cholesky: CgSettings,
    /// `cholesky`.
    pub cholesky: CholeskySettings,
    /// `multigrid`.
    pub multigrid: MultigridSettings,
}

impl BackendSettings {
    /// Every backend's defaults.
    pub const DEFAULT: Self = Self {
        dense_lu: DenseLuSettings::DEFAULT,
        cg: CgSettings::DEFAULT,
        cg_cholesky: CgSettings::DEFAULT,
        cholesky: CholeskySettings::DEFAULT,
        multigrid: MultigridSettings::DEFAULT,
    };

    /// Checks the settings of the backend `kind` (none for `cholesky-refactor`; those
    /// of both backends `auto` may pick).
    pub fn validate_for(&self, kind: BackendKind) -> Result<(), SettingsError> {
        match kind {
            BackendKind::DenseLu => self.dense_lu.validate(),
            BackendKind::Cg => self.cg.validate_for(BackendKind::Cg),
            BackendKind::CgCholesky => self.cg_cholesky.validate_for(BackendKind::CgCholesky),
            BackendKind::Cholesky | BackendKind::CholeskyNd => self.cholesky.validate(),
            BackendKind::CholeskyRefactor => Ok(()),
            BackendKind::Multigrid => self.multigrid.validate(),
            BackendKind::Auto => self
                .cholesky
                .validate()
                .and_then(|()| self.multigrid.validate()),
        }
    }

    /// Checks every backend's settings.
    pub fn validate(&self) -> Result<(), SettingsError> {
        BackendKind::CONCRETE
            .into_iter()
            .try_for_each(|kind| self.validate_for(kind))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;
    use thermofrac_model::SolverError;
    use thermofrac_model::{Ensemble, LateralBoundary, Lattice, PorosityEnsemble, SparsityPattern};

    fn pattern() -> Arc<SparsityPattern> {
        let lattice = Lattice::square(6, 6, LateralBoundary::Periodic).unwrap();
        Arc::new(SparsityPattern::new(&lattice))
    }

    #[test]
    fn the_descriptions_are_the_defaults_in_words() {
        let expected = [
            (
                BackendKind::Auto,
                "picks from the problem size: cholesky at every size measured",
            ),
            (
                BackendKind::DenseLu,
                "nalgebra dense LU inverse, Sherman–Morrison per break; at most 4000 unknowns",
            ),
            (
                BackendKind::Cg,
                "Jacobi-preconditioned CG over sprs, warm start, residual 1e-10",
            ),
            (
                BackendKind::CgCholesky,
                "CG preconditioned by the last full Cholesky factor, refreshed past 16 iterations",
            ),
            (
                BackendKind::Cholesky,
                "faer sparse Cholesky, analysis once, rank-1 downdates per break",
            ),
            (
                BackendKind::CholeskyRefactor,
                "faer sparse Cholesky, analysis once, refactor per change",
            ),
            (
                BackendKind::Multigrid,
                "CG preconditioned by a smoothed-aggregation multigrid V-cycle, warm start, residual 1e-10 (1e-6 for a clear quasi-static pick)",
            ),
        ];
        for (kind, text) in expected {
            assert_eq!(kind.description(), text);
        }
        let mut settings = BackendSettings::DEFAULT;
        settings.cg.tolerance = 1e-14;
        assert!(
            BackendKind::Cg
                .describe(&settings)
                .ends_with("residual 1e-14")
        );
    }

    #[test]
    fn the_defaults_are_valid_and_nonsense_is_refused() {
        assert_eq!(BackendSettings::default(), BackendSettings::DEFAULT);
        BackendSettings::DEFAULT.validate().unwrap();
        let refused = |change: fn(&mut BackendSettings), backend: &str, setting: &str| {
            let mut settings = BackendSettings::DEFAULT;
            change(&mut settings);
            let e = settings.validate().unwrap_err();
            assert_eq!((e.backend, e.setting), (backend, setting), "{e}");
        };
        refused(|s| s.cg.tolerance = 0.0, "cg", "tolerance");
        refused(|s| s.cg.tolerance = 1.0, "cg", "tolerance");
        refused(|s| s.cg.tolerance = f64::NAN, "cg", "tolerance");
        refused(|s| s.cg.refresh_iterations = 0, "cg", "refresh_iterations");
        refused(
            |s| s.cg_cholesky.tolerance = -1e-10,
            "cg-cholesky",
            "tolerance",
        );
        refused(
            |s| s.cholesky.refresh_after_updates = 0,
            "cholesky",
            "refresh_after_updates",
        );
        refused(
            |s| s.cholesky.full_solve_every = 0,
            "cholesky",
            "full_solve_every",
        );
        refused(|s| s.multigrid.tolerance = 1.0, "multigrid", "tolerance");
        refused(
            |s| s.multigrid.max_iterations = 0,
            "multigrid",
            "max_iterations",
        );
        refused(
            |s| s.multigrid.rebuild_slowdown = 0.9,
            "multigrid",
            "rebuild_slowdown",
        );
        refused(
            |s| s.multigrid.rebuild_slowdown = f64::NAN,
            "multigrid",
            "rebuild_slowdown",
        );
        refused(|s| s.multigrid.coarse_size = 0, "multigrid", "coarse_size");
        refused(
            |s| s.multigrid.search_tolerance = 0.0,
            "multigrid",
            "search_tolerance",
        );
        refused(|s| s.dense_lu.limit = 0, "dense-lu", "limit");
        refused(
            |s| s.dense_lu.contrast_limit = 0.5,
            "dense-lu",
            "contrast_limit",
        );
        refused(|s| s.dense_lu.refresh = 0, "dense-lu", "refresh");
        refused(
            |s| s.dense_lu.force_tolerance = 2.0,
            "dense-lu",
            "force_tolerance",
        );
        refused(
            |s| s.dense_lu.max_corrections = 0,
            "dense-lu",
            "max_corrections",
        );
        refused(
            |s| s.dense_lu.floor_tolerance = 1e-12,
            "dense-lu",
            "floor_tolerance",
        );
        refused(
            |s| s.dense_lu.min_denominator = 0.0,
            "dense-lu",
            "min_denominator",
        );
        // Each backend checks only its own settings.
        let mut settings = BackendSettings::DEFAULT;
        settings.cg.tolerance = 0.0;
        assert!(
            BackendKind::Cholesky
                .create_with(&pattern(), &settings)
                .is_ok()
        );
        let e = BackendKind::Cg
            .create_with(&pattern(), &settings)
            .err()
            .unwrap();
        assert_eq!(
            e.to_string(),
            "backend cg: factorisation failed: setting tolerance = 0 must be in (0, 1)"
        );
    }

    #[test]
    fn settings_reach_the_backends() {
        let pattern = pattern();
        let mut settings = BackendSettings::DEFAULT;
        settings.dense_lu.limit = pattern.dofs() - 1;
        let e = BackendKind::DenseLu
            .create_with(&pattern, &settings)
            .err()
            .unwrap();
        assert!(matches!(e, SolverError::TooLarge { limit, .. } if limit == pattern.dofs() - 1));
        assert!(
            BackendKind::DenseLu
                .accepts_with(pattern.dofs(), &settings)
                .is_err()
        );
        assert!(BackendKind::DenseLu.accepts(pattern.dofs()).is_ok());
        // cholesky searches from `search_from` unknowns.
        settings.cholesky.search_from = 0;
        let mut searching = BackendKind::Cholesky
            .create_with(&pattern, &settings)
            .unwrap();
        assert!(searching.most_loaded_search().is_some());
        let mut plain = BackendKind::Cholesky.create(&pattern).unwrap();
        assert!(plain.most_loaded_search().is_none());
    }

    #[test]
    fn every_backend_names_itself_in_its_errors() {
        // Solving before any network is loaded fails, naming the backend.
        let lattice = Arc::new(Lattice::square(6, 6, LateralBoundary::Periodic).unwrap());
        let ensemble = Ensemble::homogeneous(lattice, 0.0, 1, PorosityEnsemble::Redrawn).unwrap();
        let (pattern, network) = (ensemble.system(), ensemble.network(0).unwrap());
        for kind in [
            BackendKind::DenseLu,
            BackendKind::CgCholesky,
            BackendKind::Cholesky,
            BackendKind::CholeskyRefactor,
            BackendKind::Multigrid,
        ] {
            let mut backend = kind.create(pattern).unwrap();
            assert_eq!(backend.name(), kind.name());
            let mut x = vec![0.0; pattern.dofs()];
            match backend.solve_unit_load(&network, &mut x) {
                Err(SolverError::Factorisation { backend, .. }) => {
                    assert_eq!(backend, kind.name())
                }
                other => panic!("{kind}: {other:?}"),
            }
        }
    }
}
