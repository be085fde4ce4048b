//! What a run made: the files, and the figures a person wants to see first
//! (tiling fidelity, print time, filament). Written as `report.json` beside
//! the artifacts, so the daemon and scripts read the same numbers.
use serde::{Deserialize, Serialize};

use crate::progress::Stage;
use crate::spec::TargetKind;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    pub name: String,
    pub target: TargetKind,
    pub profile: String,
    pub material: String,
    /// Files written to the output folder, in the order the stages wrote them.
    pub artifacts: Vec<String>,
    pub tiling: Option<TilingSummary>,
    pub print: Option<PrintSummary>,
    pub sla: Option<SlaSummary>,
    #[serde(default)]
    pub laser: Option<LaserSummary>,
    #[serde(default)]
    pub shell: Option<ShellSummary>,
    #[serde(default)]
    pub fem: Option<FemSummary>,
    /// The solid the machine stage sliced or rasterised.
    #[serde(default)]
    pub sliced: Option<SlicedPart>,
    pub stages: Vec<StageTime>,
}

/// What the machine stage was given: with `[fem] optimize`, the part the strength loop ended with, not the one the
/// pattern stages designed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlicedPart {
    /// Its file among the artifacts (`panel.stl`, `optimized_panel.stl`, `shell.stl`; empty for a mesh given to
    /// `run_mesh`).
    pub mesh: String,
    pub volume_cm3: f64,
    /// Made by the `[fem] optimize` loop.
    pub optimized: bool,
}

/// A shell made by the run (the full figures are in shell.json).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShellSummary {
    pub tiles_cut: usize,
    pub tiles_left_solid: usize,
    pub volume_cm3: f64,
    pub size_mm: [f64; 3],
    pub min_wall_mm: f64,
}

/// The strength check of the run's part (the full figures are in fem.json).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FemSummary {
    pub safety_factor: f64,
    pub required_safety_factor: f64,
    pub passes: bool,
    pub max_von_mises_mpa: f64,
    pub max_displacement_mm: f64,
    /// Solves made (1 without `optimize`).
    pub iterations: usize,
    /// Volume of the solid of the last solve (mm³): with `optimize`, the optimised part's.
    #[serde(default)]
    pub volume_mm3: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TilingSummary {
    pub primary: String,
    pub secondary: String,
    /// The secondary shape was chosen from the library (one shape given).
    pub suggested: bool,
    pub rule: String,
    pub energy: f64,
    /// Liu Eq. 3 (φ, lower is closer) of the solid and hollow tiles.
    pub fidelity_solid: f64,
    pub fidelity_hollow: f64,
}

/// An FDM print made by the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PrintSummary {
    /// The G-code file, in the output folder.
    pub gcode: String,
    pub layers: usize,
    pub time_s: f64,
    pub filament_mm: f64,
    pub filament_g: f64,
    /// The model's size on the bed, x × y × z.
    pub size_mm: [f64; 3],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlaSummary {
    pub archive: String,
    pub layers: usize,
    pub time_s: f64,
    pub resin_ml: f64,
    pub support_points: usize,
}

/// A laser-cut sheet made by the run (the full figures are in laser.json).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LaserSummary {
    /// Connected pieces the sheet falls apart into (two for the one-piece variant).
    pub pieces: usize,
    pub bridges: usize,
    pub min_bridge_width_mm: Option<f64>,
    pub cut_length_mm: f64,
    pub time_s: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageTime {
    pub stage: Stage,
    pub seconds: f64,
}

impl Report {
    /// A report with nothing made yet.
    pub fn empty(spec: &crate::DesignSpec) -> Self {
        Self {
            name: spec.name.clone(),
            target: spec.target.kind,
            profile: spec.profile.clone(),
            material: spec.material.clone(),
            artifacts: Vec::new(),
            tiling: None,
            print: None,
            sla: None,
            laser: None,
            shell: None,
            fem: None,
            sliced: None,
            stages: Vec::new(),
        }
    }

    /// One line for a job's message or a terminal.
    pub fn one_line(&self) -> String {
        let mut parts = Vec::new();
        if let Some(t) = &self.tiling {
            parts.push(format!(
                "{}/{}{} {} tiling, fidelity φ solid {:.3} hollow {:.3}",
                t.primary,
                t.secondary,
                if t.suggested { " (suggested)" } else { "" },
                t.rule,
                t.fidelity_solid,
                t.fidelity_hollow
            ));
        }
        if let Some(p) = &self.print {
            parts.push(format!(
                "print {} layers, {}, filament {:.2} m ({:.1} g)",
                p.layers,
                dualtile_gcode::writer::duration(p.time_s),
                p.filament_mm / 1000.0,
                p.filament_g
            ));
        }
        if let Some(s) = &self.sla {
            parts.push(format!("SLA {} layers, {:.0} min, resin {:.1} ml", s.layers, s.time_s / 60.0, s.resin_ml));
        }
        if let Some(l) = &self.laser {
            parts.push(format!(
                "laser sheet {} pieces, {} bridges, cut {:.0} mm, about {:.0} min",
                l.pieces,
                l.bridges,
                l.cut_length_mm,
                l.time_s / 60.0
            ));
        }
        if let Some(s) = &self.shell {
            parts.push(format!(
                "shell {} tiles cut, {:.1} cm³, {:.0} × {:.0} × {:.0} mm",
                s.tiles_cut, s.volume_cm3, s.size_mm[0], s.size_mm[1], s.size_mm[2]
            ));
        }
        if let Some(f) = &self.fem {
            parts.push(format!(
                "FEM safety factor {:.2} (required {:.2}: {}), max von Mises {:.2} MPa",
                f.safety_factor,
                f.required_safety_factor,
                if f.passes { "passes" } else { "FAILS" },
                f.max_von_mises_mpa
            ));
        }
        if let Some(s) = self.sliced.as_ref().filter(|s| s.optimized) {
            parts.push(format!("printed: the optimised part {} ({:.1} cm³)", s.mesh, s.volume_cm3));
        }
        if parts.is_empty() { format!("{} target done", self.target) } else { parts.join("; ") }
    }

    /// The G-code to print, if the run made one.
    pub fn gcode(&self) -> Option<&str> {
        self.print.as_ref().map(|p| p.gcode.as_str())
    }
}
