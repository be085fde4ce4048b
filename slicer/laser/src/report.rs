//! laser.json: what comes off the cutter and how long it takes.
use serde::Serialize;

use crate::design::Bridge;
use crate::{LaserJob, PieceKind};

#[derive(Debug, Clone, Serialize)]
pub struct Piece {
    pub kind: PieceKind,
    pub area_mm2: f64,
    /// [[min x, min y], [max x, max y]] in sheet mm (y up, origin at the lower left).
    pub bbox_mm: [[f64; 2]; 2],
}

#[derive(Debug, Clone, Serialize)]
pub struct LaserReport {
    pub cutter: String,
    pub material: String,
    pub sheet_mm: [f64; 2],
    pub kerf_mm: f64,
    pub piece_count: usize,
    pub pieces: Vec<Piece>,
    /// The bridge width asked for (the material's minimum unless raised).
    pub bridge_width_mm: f64,
    /// The narrowest bridge, measured on the cut paths.
    pub min_bridge_width_mm: Option<f64>,
    pub bridge_count: usize,
    pub bridges: Vec<Bridge>,
    pub cut_path_count: usize,
    pub total_cut_length_mm: f64,
    pub travel_length_mm: f64,
    pub estimated_time_s: f64,
    /// Hollow crumbs narrower than the kerf, merged into the solid piece.
    pub merged_scraps: usize,
    /// Parts of tiles clipped by the frames that were cut loose or thinner than a bridge, given to the other piece.
    pub dropped_at_frames: usize,
    /// The affine map from tiling.json coordinates to sheet mm, as [[a, b, tx], [c, d, ty]]
    /// (x' = a·x + b·y + tx): what a check needs to find each tile on the sheet.
    pub placement: [[f64; 3]; 2],
}

fn round(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

impl LaserReport {
    pub fn of(job: &LaserJob) -> Self {
        let piece = |kind: PieceKind, region: &dualtile_geom::Region| {
            let b = region.bbox();
            Piece {
                kind,
                area_mm2: round(region.area()),
                bbox_mm: [[round(b.min.x), round(b.min.y)], [round(b.max.x), round(b.max.y)]],
            }
        };
        let pieces: Vec<Piece> = [(PieceKind::Solid, &job.solid_piece), (PieceKind::Hollow, &job.hollow_piece)]
            .into_iter()
            .filter(|(_, r)| !r.is_empty())
            .map(|(k, r)| piece(k, r))
            .collect();
        let piece_count = job.solid_piece.parts.len() + job.hollow_piece.parts.len();
        let m = job.placement.matrix2;
        let t = job.placement.translation;
        Self {
            cutter: job.cutter.clone(),
            material: job.material.clone(),
            sheet_mm: job.sheet_mm,
            kerf_mm: job.kerf_mm,
            piece_count,
            pieces,
            bridge_width_mm: job.bridge_width_mm,
            min_bridge_width_mm: job.min_bridge_width_mm().map(round),
            bridge_count: job.bridges.len(),
            bridges: job
                .bridges
                .iter()
                .map(|b| Bridge { at: b.at.map(round), width_mm: round(b.width_mm), ..*b })
                .collect(),
            cut_path_count: job.paths.len(),
            total_cut_length_mm: round(job.cut_length_mm),
            travel_length_mm: round(job.travel_length_mm),
            estimated_time_s: round(job.estimated_time_s),
            merged_scraps: job.merged_scraps,
            dropped_at_frames: job.dropped_at_frames,
            placement: [[m.x_axis.x, m.y_axis.x, t.x], [m.x_axis.y, m.y_axis.y, t.y]],
        }
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a report always serialises") + "\n"
    }
}
