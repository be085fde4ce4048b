//! One function per stage: each calls its stage crate with the job's
//! options, writes that stage's artifacts into the output folder and returns
//! what the summary needs. Errors say whether the input was at fault.
use std::path::Path;

use dualtile_gcode::{Thumbnail, WriterOptions};
use dualtile_mesh::Mesh;
use dualtile_profiles::{FdmPrinter, Filament, Resin, SlaPrinter};
use dualtile_sla::archive::{ArchiveMeta, write_sl1};
use dualtile_sla::{SlaError, SlaOptions};
use dualtile_slice::{SliceError, SliceOptions, place::place_on_bed, preview};
use dualtile_tiling::{SearchError, SearchOptions, Shape, ShapeOptions, Tiling, library};

use crate::out::OutDir;
use crate::progress::{Stage, Tracker};
use crate::report::{PrintSummary, SlaSummary, TilingSummary};
use crate::{PRINT_GCODE, PipelineError};

/// Files the FDM stage writes besides the G-code.
pub const LAYERS_PNG: &str = "layers.png";
pub const SLA_ARCHIVE: &str = "part.sl1";
pub const SLA_PREVIEW: &str = "part-preview.png";

/// A spec's shape: `file:NAME` (a file in `files`) or a library name.
pub fn load_shape(field: &str, spec: &str, files: &Path) -> Result<Shape, PipelineError> {
    let options = ShapeOptions::default();
    let input = |message: String| PipelineError::Input { stage: Stage::Tiling, field: field.to_owned(), message };
    match spec.strip_prefix("file:") {
        Some(name) => dualtile_tiling::load_shape(&files.join(name), &options).map_err(|e| input(e.to_string())),
        None => match library::builtin_shape(spec, &options) {
            Some(result) => result.map_err(|e| input(format!("library shape `{spec}`: {e}"))),
            None => Err(input(format!("no library shape `{spec}`"))),
        },
    }
}

/// The tiling stage: the best tiling of the spec's shapes (with one shape,
/// of it and the library shape that suits it best), written as tiling.json,
/// tiling.svg, tiling.png and fidelity.png.
pub fn tiling(
    shapes: &[String],
    files: &Path,
    options: &SearchOptions,
    out: &OutDir,
    run: &mut Tracker<'_>,
) -> Result<(Tiling, TilingSummary, Vec<String>), PipelineError> {
    run.begin(Stage::Tiling)?;
    let mut options = options.clone();
    options.cancel = run.cancel();
    let options = &options;
    let s1 = load_shape("shapes[0]", &shapes[0], files)?;
    let search = |e: SearchError| {
        if e == SearchError::Cancelled {
            return PipelineError::Cancelled(Stage::Tiling);
        }
        let input = matches!(e, SearchError::BadOption { .. } | SearchError::NoValidScheme { .. });
        let message = e.to_string();
        if input {
            PipelineError::Input { stage: Stage::Tiling, field: "shapes".into(), message }
        } else {
            PipelineError::Stage { stage: Stage::Tiling, message }
        }
    };
    let (best, secondary, suggested) = if let Some(second) = shapes.get(1) {
        let s2 = load_shape("shapes[1]", second, files)?;
        run.at(0.1);
        let found = dualtile_tiling::tile(&s1, &s2, 1, options).map_err(search)?;
        let best = found.into_iter().next().ok_or_else(|| PipelineError::Stage {
            stage: Stage::Tiling,
            message: "the search returned no tiling".into(),
        })?;
        (best, s2.name, false)
    } else {
        let library: Vec<Shape> = library::builtin().into_iter().filter(|s| s.name != s1.name).collect();
        run.at(0.1);
        let ranked = dualtile_tiling::suggest(&s1, &library, 3, options).map_err(search)?;
        let top = ranked.into_iter().next().ok_or_else(|| PipelineError::Input {
            stage: Stage::Tiling,
            field: "shapes".into(),
            message: format!("no library shape can be coupled with `{}`", s1.name),
        })?;
        (top.best, top.shape.name, true)
    };
    run.at(0.9);
    let tiling = Tiling::from_candidate(&best, &s1.name, &secondary, best.coupled.lambda);
    let names = out.write_dir(|dir| tiling.write(dir).map_err(|e| PipelineError::io(dir, e)))?;
    let summary = TilingSummary {
        primary: s1.name,
        secondary,
        suggested,
        rule: tiling.rule.name().to_owned(),
        energy: tiling.energy,
        fidelity_solid: tiling.fidelity.solid,
        fidelity_hollow: tiling.fidelity.hollow,
    };
    Ok((tiling, summary, names))
}

/// FDM: place the mesh on the bed, slice it, write `print.gcode` (with
/// thumbnails) and `layers.png`.
pub fn fdm(
    mesh: &Mesh,
    printer: &FdmPrinter,
    filament: &Filament,
    options: &SliceOptions,
    out: &OutDir,
    run: &mut Tracker<'_>,
) -> Result<(PrintSummary, Vec<String>), PipelineError> {
    run.begin(Stage::Slice)?;
    let mut options = options.clone();
    options.cancel = run.cancel();
    let options = &options;
    let slice_err = |e: SliceError| match e {
        SliceError::Cancelled => PipelineError::Cancelled(Stage::Slice),
        SliceError::EmptyMesh | SliceError::NothingToPrint | SliceError::DoesNotFit { .. } => {
            PipelineError::Input { stage: Stage::Slice, field: "target".into(), message: e.to_string() }
        }
        other => PipelineError::Stage { stage: Stage::Slice, message: other.to_string() },
    };
    let placed = place_on_bed(mesh, &printer.bed, None).map_err(slice_err)?;
    let (min, max) = bounds(&placed);
    let sliced = dualtile_slice::slice(&placed, printer, filament, options).map_err(slice_err)?;
    run.begin(Stage::Gcode)?;
    let stage = |message: String| PipelineError::Stage { stage: Stage::Gcode, message };
    let mut writer = WriterOptions::default();
    writer.cancel = run.cancel();
    for (width, height) in [(16, 16), (220, 124)] {
        let png = preview::thumbnail_png(&sliced.plan, width, height).map_err(|e| stage(e.to_string()))?;
        writer.thumbnails.push(Thumbnail { width, height, png });
    }
    let gcode = dualtile_gcode::write(&sliced.plan, printer, filament, &writer).map_err(|e| match e {
        dualtile_gcode::WriteError::Cancelled => PipelineError::Cancelled(Stage::Gcode),
        other => stage(other.to_string()),
    })?;
    run.check()?;
    run.at(0.6);
    let layers_png = preview::layers_png(&sliced.plan, &preview::chosen_layers(&sliced.plan), 400)
        .map_err(|e| stage(e.to_string()))?;
    run.check()?;
    out.write(PRINT_GCODE, gcode.text.as_bytes())?;
    out.write(LAYERS_PNG, &layers_png)?;
    let summary = PrintSummary {
        gcode: PRINT_GCODE.to_owned(),
        layers: sliced.plan.layers.len(),
        time_s: gcode.time_s,
        filament_mm: gcode.filament_mm,
        filament_g: gcode.filament_g,
        size_mm: [max[0] - min[0], max[1] - min[1], max[2] - min[2]],
    };
    Ok((summary, vec![PRINT_GCODE.to_owned(), LAYERS_PNG.to_owned()]))
}

/// SLA: supports, layer images and the `.sl1` archive, plus a preview.
pub fn sla(
    mesh: &Mesh,
    meta: &ArchiveMeta,
    printer: &SlaPrinter,
    resin: &Resin,
    options: &SlaOptions,
    out: &OutDir,
    run: &mut Tracker<'_>,
) -> Result<(SlaSummary, Vec<String>), PipelineError> {
    run.begin(Stage::Sla)?;
    let sla_err = |e: SlaError| match e {
        SlaError::EmptyMesh | SlaError::TooWide { .. } | SlaError::TooTall { .. } | SlaError::Option { .. } => {
            PipelineError::Input { stage: Stage::Sla, field: "target".into(), message: e.to_string() }
        }
        other => PipelineError::Stage { stage: Stage::Sla, message: other.to_string() },
    };
    let plan = dualtile_sla::plan(mesh, printer, options).map_err(sla_err)?;
    run.at(0.3);
    run.check()?;
    let layers = dualtile_sla::render(&plan).map_err(sla_err)?;
    run.at(0.8);
    run.check()?;
    let mut stats = None;
    out.write_with(SLA_ARCHIVE, |w| {
        stats = Some(write_sl1(w, &plan, &layers, printer, resin, meta).map_err(sla_err)?);
        Ok(())
    })?;
    let preview = dualtile_sla::preview::render(&plan, 1200, 900).map_err(sla_err)?;
    out.write(SLA_PREVIEW, &preview)?;
    let stats = stats.expect("write_with ran the closure");
    let summary = SlaSummary {
        archive: SLA_ARCHIVE.to_owned(),
        layers: stats.layers,
        time_s: stats.print_time_s,
        resin_ml: stats.used_material_ml,
        support_points: plan.points.len(),
    };
    Ok((summary, vec![SLA_ARCHIVE.to_owned(), SLA_PREVIEW.to_owned()]))
}

fn bounds(mesh: &Mesh) -> ([f64; 3], [f64; 3]) {
    let mut min = [f64::INFINITY; 3];
    let mut max = [f64::NEG_INFINITY; 3];
    for v in &mesh.vertices {
        for (axis, value) in [v.x, v.y, v.z].into_iter().enumerate() {
            min[axis] = min[axis].min(value);
            max[axis] = max[axis].max(value);
        }
    }
    (min, max)
}
