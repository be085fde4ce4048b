//! What the dashboard shows before a job is submitted: the shape library's
//! outlines (its thumbnails), a shape's outline, the `suggest` ranking of
//! partners for one shape with their tilings, and a preview run that
//! computes only the tiling (and, for a panel, its pattern and panel) of a
//! spec, never the slow machine stages.
use std::path::Path;

use dualtile_tiling::{Shape, library};

use crate::progress::{Control, Stage, Tracker};
use crate::report::Report;
use crate::spec::{DesignSpec, TargetKind};
use crate::{Inputs, PipelineError, StageOptions, stages, targets};

/// A shape's outline in its own coordinates (mm, y up), for a thumbnail.
#[derive(Debug, Clone, PartialEq)]
pub struct Outline {
    pub name: String,
    pub points: Vec<[f64; 2]>,
}

fn outline(shape: &Shape) -> Outline {
    Outline { name: shape.name.clone(), points: shape.outline.points().iter().map(|p| [p.x, p.y]).collect() }
}

/// Every shipped library shape, sorted by name.
pub fn library_outlines() -> Vec<Outline> {
    library::builtin().iter().map(outline).collect()
}

/// The outline of a spec's shape (`file:NAME` in `files`, or a library
/// name), or why it cannot be read as a shape.
pub fn shape_outline(field: &str, spec: &str, files: &Path) -> Result<Outline, PipelineError> {
    stages::load_shape(field, spec, files).map(|s| outline(&s))
}

/// One partner `suggest` found, with its tiling drawn.
#[derive(Debug, Clone)]
pub struct Suggested {
    pub name: String,
    pub energy: f64,
    pub fidelity_solid: f64,
    pub fidelity_hollow: f64,
    pub rule: String,
    /// The tiling's preview picture (tiling.png of a job with this pair).
    pub png: Vec<u8>,
}

/// The best `top` library partners for the spec's first shape, ranked as a
/// one-shape job ranks them (with the spec's tiling options).
pub fn suggest(spec: &DesignSpec, inputs: &Inputs<'_>, top: usize) -> Result<Vec<Suggested>, PipelineError> {
    let options = StageOptions::from_spec(spec).map_err(PipelineError::Spec)?;
    let field = "shapes[0]";
    let first = spec.shapes.first().ok_or_else(|| PipelineError::Input {
        stage: Stage::Tiling,
        field: "shapes".into(),
        message: "pick a shape to find partners for".into(),
    })?;
    let s1 = stages::load_shape(field, first, inputs.files)?;
    let partners: Vec<Shape> = library::builtin().into_iter().filter(|s| s.name != s1.name).collect();
    let ranked = dualtile_tiling::suggest(&s1, &partners, top, &options.tiling).map_err(|e| PipelineError::Input {
        stage: Stage::Tiling,
        field: "shapes".into(),
        message: e.to_string(),
    })?;
    ranked
        .into_iter()
        .take(top)
        .map(|s| {
            let tiling =
                dualtile_tiling::Tiling::from_candidate(&s.best, &s1.name, &s.shape.name, options.tiling.morph.lambda);
            let png =
                tiling.png().map_err(|e| PipelineError::Stage { stage: Stage::Tiling, message: e.to_string() })?;
            Ok(Suggested {
                name: s.shape.name,
                energy: s.energy,
                fidelity_solid: tiling.fidelity.solid,
                fidelity_hollow: tiling.fidelity.hollow,
                rule: tiling.rule.name().to_owned(),
                png,
            })
        })
        .collect()
}

/// Compute what a preview shows into `out_dir`: the tiling files, and for a
/// panel target also the connectors and the panel (panel.png and its
/// siblings). The spec is checked as at submission first; nothing is sliced.
pub fn preview(
    spec: &DesignSpec,
    inputs: &Inputs<'_>,
    out_dir: &Path,
    control: Control<'_>,
) -> Result<Report, PipelineError> {
    crate::validate(spec, inputs.profiles).map_err(PipelineError::Spec)?;
    let stages = match spec.target.kind {
        TargetKind::Panel => vec![Stage::Tiling, Stage::Pattern, Stage::Panel],
        _ => vec![Stage::Tiling],
    };
    crate::execute(spec, inputs, out_dir, control, stages, |spec, inputs, job, run: &mut Tracker<'_>| {
        match spec.target.kind {
            TargetKind::Panel => targets::panel_only(spec, inputs, job, run).map(|(_, report)| report),
            _ => targets::tiling(spec, inputs, job, run),
        }
    })
}
