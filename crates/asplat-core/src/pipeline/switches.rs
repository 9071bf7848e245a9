//! The stages a fit can go without (`fit --without`), so that what each
//! stage does can be measured against the same fit without it
//! (`scripts/stage-ablation.sh`, `docs/method.md`).
use crate::error::CoreError;

/// A stage of the fit that can be switched off.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// A mesh's vertices that no face uses, off the faces, left out.
    StrayVertices,
    /// Samples on a mesh's faces (centroids, large faces' grids).
    FaceSamples,
    /// The statistical outlier filter of point clouds.
    Outliers,
    /// The support halved where detail needs it.
    AdaptiveSupport,
    /// A cubic or quartic lowered to the quadric where the noise allows.
    LoweredDegree,
    /// The ring trim of discs standing past the data.
    Trim,
    /// The inset of discs at open boundaries.
    Inset,
    /// Clip lines.
    Clip,
    /// The hole repair after the trim, inset and clamp.
    Repair,
    /// The global pass removing redundant discs.
    Prune,
    /// The scatter test (no normal condition at a cloud's scatter).
    Scatter,
}

impl Stage {
    /// Every stage, in the fit's order.
    pub const ALL: [Stage; 11] = [
        Stage::StrayVertices,
        Stage::FaceSamples,
        Stage::Outliers,
        Stage::AdaptiveSupport,
        Stage::LoweredDegree,
        Stage::Scatter,
        Stage::Trim,
        Stage::Inset,
        Stage::Repair,
        Stage::Prune,
        Stage::Clip,
    ];

    /// The stage's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Stage::StrayVertices => "strays",
            Stage::FaceSamples => "face-samples",
            Stage::Outliers => "outliers",
            Stage::AdaptiveSupport => "adaptive-support",
            Stage::LoweredDegree => "lowered-degree",
            Stage::Trim => "trim",
            Stage::Inset => "inset",
            Stage::Clip => "clip",
            Stage::Repair => "repair",
            Stage::Prune => "prune",
            Stage::Scatter => "scatter",
        }
    }
}

/// A set of stages switched off.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Without(u32);

impl Without {
    /// No stage switched off.
    pub const NONE: Without = Without(0);

    /// Whether `stage` is switched off.
    pub fn has(self, stage: Stage) -> bool {
        self.0 & (1 << stage as u32) != 0
    }

    /// This set with `stage` switched off too.
    pub fn and(self, stage: Stage) -> Self {
        Without(self.0 | 1 << stage as u32)
    }

    /// The stages of a comma-separated list of names ("" for none).
    pub fn parse(list: &str) -> Result<Self, CoreError> {
        let mut w = Without::NONE;
        for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let stage = Stage::ALL.into_iter().find(|s| s.name() == name);
            let Some(stage) = stage else {
                let names: Vec<_> = Stage::ALL.iter().map(|s| s.name()).collect();
                return Err(CoreError::InvalidParameter(format!(
                    "no stage '{name}' to go without (the stages: {})",
                    names.join(", ")
                )));
            };
            w = w.and(stage);
        }
        Ok(w)
    }

    /// The names of the stages switched off, in the fit's order.
    pub fn names(self) -> Vec<&'static str> {
        Stage::ALL
            .into_iter()
            .filter(|s| self.has(*s))
            .map(Stage::name)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_back_to_the_same_stages() {
        for s in Stage::ALL {
            let w = Without::parse(s.name()).unwrap();
            assert!(w.has(s));
            assert_eq!(w.names(), vec![s.name()]);
            for t in Stage::ALL.into_iter().filter(|t| *t != s) {
                assert!(!w.has(t), "{} also switched {}", s.name(), t.name());
            }
        }
        let w = Without::parse("trim, prune").unwrap();
        assert_eq!(w.names(), vec!["trim", "prune"]);
        assert_eq!(Without::parse("").unwrap(), Without::NONE);
        assert!(Without::parse("trim,bogus").is_err());
    }
}
