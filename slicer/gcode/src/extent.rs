//! What the scheduler must know about a G-code file it did not make (an
//! upload from a slicer): where it extrudes, to tell whether it fits a bed.
use serde::{Deserialize, Serialize};

/// The box swept by extruding moves, in the file's own (bed) coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Extent {
    pub min_mm: [f64; 3],
    pub max_mm: [f64; 3],
}

impl Extent {
    /// Whether it lies on a bed of `size` (x, y, max height) with `slack`
    /// to spare for rounding, a purge line at the edge and the like.
    pub fn fits(&self, size: [f64; 3], slack_mm: f64) -> bool {
        (0..3).all(|i| self.min_mm[i] >= -slack_mm && self.max_mm[i] <= size[i] + slack_mm)
    }
}

/// Whether `line` is a slicer's mark that a layer starts: `;LAYER_CHANGE`
/// (PrusaSlicer, SuperSlicer, OrcaSlicer and our writer) or `;LAYER:n` (Cura).
fn is_layer_mark(line: &str) -> bool {
    let line = line.trim_start();
    line.starts_with(";LAYER_CHANGE") || line.starts_with(";LAYER:")
}

/// The extent of `text`'s extruding moves, or `None` if nothing extrudes.
/// Follows G90/G91 (absolute/relative axes), M82/M83 (extruder) and G92;
/// unreadable lines are skipped (the printer driver refuses them later).
///
/// In a file with layer marks only the extrusion from the first layer on
/// counts: before it runs the printer's own start G-code, whose intro line is
/// drawn outside the nominal bed on purpose (a Prusa MK3S's at Y = -3 mm), and
/// which the printer's profile vouches for.
pub fn gcode_extent(text: &str) -> Option<Extent> {
    let mut pos = [0.0_f64; 3];
    let mut e = 0.0_f64;
    let (mut relative, mut relative_e) = (false, false);
    // One pass: the extent before the first layer mark and from it on; the
    // latter wins once a mark has been seen.
    let mut before_layers: Option<Extent> = None;
    let mut from_layers: Option<Extent> = None;
    let mut layered = false;
    for line in text.lines() {
        layered |= is_layer_mark(line);
        let extent = if layered { &mut from_layers } else { &mut before_layers };
        let Ok(line) = crate::parse_line(line) else { continue };
        let Some(c) = line.command else { continue };
        if c.letter == 'G' && c.subcode.is_none() {
            match c.code {
                0 | 1 => {
                    let from = pos;
                    for (i, axis) in ['X', 'Y', 'Z'].into_iter().enumerate() {
                        if let Some(v) = c.get(axis) {
                            pos[i] = if relative { pos[i] + v } else { v };
                        }
                    }
                    let extrudes = c.get('E').is_some_and(|v| {
                        let grows = if relative_e { v > 0.0 } else { v > e };
                        e = if relative_e { e + v } else { v };
                        grows
                    });
                    if extrudes && from != pos {
                        let ext = extent.get_or_insert(Extent { min_mm: pos, max_mm: pos });
                        for p in [from, pos] {
                            for (i, v) in p.into_iter().enumerate() {
                                ext.min_mm[i] = ext.min_mm[i].min(v);
                                ext.max_mm[i] = ext.max_mm[i].max(v);
                            }
                        }
                    }
                }
                28 => {
                    // Homing: the axes named (or all) go to 0.
                    let all = !['X', 'Y', 'Z'].iter().any(|&a| c.has(a));
                    for (i, axis) in ['X', 'Y', 'Z'].into_iter().enumerate() {
                        if all || c.has(axis) {
                            pos[i] = 0.0;
                        }
                    }
                }
                // As in Marlin, G90/G91 set the extruder's mode too; M82/M83 after them set it alone.
                90 => (relative, relative_e) = (false, false),
                91 => (relative, relative_e) = (true, true),
                92 => {
                    for (i, axis) in ['X', 'Y', 'Z'].into_iter().enumerate() {
                        if let Some(v) = c.get(axis) {
                            pos[i] = v;
                        }
                    }
                    if let Some(v) = c.get('E') {
                        e = v;
                    }
                }
                _ => {}
            }
        } else if c.is('M', 82) {
            relative_e = false;
        } else if c.is('M', 83) {
            relative_e = true;
        }
    }
    if layered { from_layers } else { before_layers }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_extruding_moves_count_in_either_mode() {
        let text = "G90\nM83\nG28\nG1 Z0.2 F600\nG1 X250 Y200 ; travel far\nG1 X10 Y10\n\
                    G1 X60 Y10 E2.5\nG1 X60 Y40 E-0.8 ; retract while moving\nG91\nG1 Z5\nG90\n\
                    M82\nG92 E0\nG1 X20 Y30 Z0.4\nG1 X20 Y20 E1.0\nG1 X200 Y5 E1.0 ; no new filament\n";
        let ext = gcode_extent(text).unwrap();
        assert_eq!(ext.min_mm, [10.0, 10.0, 0.2]);
        assert_eq!(ext.max_mm, [60.0, 30.0, 0.4]);
        // G91 makes the extruder relative too, as Marlin does.
        let relative = gcode_extent("M82\nG91\nG1 X5 E1\nG1 X5 E1\n").unwrap();
        assert_eq!(relative.max_mm[0], 10.0);
        assert!(ext.fits([250.0, 210.0, 210.0], 0.0));
        assert!(!ext.fits([50.0, 210.0, 210.0], 1.0));
        assert_eq!(gcode_extent("G28\nG1 X10 Y10\nM104 S0\n"), None);
        assert_eq!(gcode_extent("garbage ### \u{0}\nG1 X1 E1\n").map(|e| e.max_mm[0]), Some(1.0));
    }

    #[test]
    fn the_start_gcode_before_the_first_layer_does_not_count() {
        // A Prusa-style intro line at Y = -3 before the first layer, then the part.
        let start = "G28 W\nG1 Z0.2\nG1 Y-3.0\nG92 E0\nG1 X60 E9\nG1 X100 E12.5\nG92 E0\n";
        let part = "G1 X50 Y50 Z0.2\nG1 X150 Y50 E3\nG1 X150 Y80 E4\n";
        for mark in [";LAYER_CHANGE\n;Z:0.2\n", ";LAYER:0\n"] {
            let ext = gcode_extent(&format!("{start}{mark}{part}")).unwrap();
            assert_eq!((ext.min_mm, ext.max_mm), ([50.0, 50.0, 0.2], [150.0, 80.0, 0.2]), "{mark}");
        }
        // Without layer marks every extruding move counts, the intro line too.
        let ext = gcode_extent(&format!("{start}{part}")).unwrap();
        assert_eq!((ext.min_mm[0], ext.min_mm[1]), (0.0, -3.0));
        assert!(!ext.fits([250.0, 210.0, 210.0], 1.0));
    }
}
