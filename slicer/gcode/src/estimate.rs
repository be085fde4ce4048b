//! Print time from G-code, the way a Marlin planner moves: each move a
//! trapezoid (accelerate, cruise, decelerate) under the profile's feedrate and
//! acceleration limits, with junction speeds limited by classic jerk, planned
//! over the whole program in a backward and a forward pass.
use dualtile_profiles::MachineLimits;

use crate::reader::Line;

/// The time estimate of a program.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Estimate {
    pub total_s: f64,
    /// Time at the end of each line, indexed like the input.
    pub elapsed_s: Vec<f64>,
    /// Filament pushed in (retractions and their recovery cancel out), mm.
    pub filament_mm: f64,
}

struct Block {
    line: usize,
    length: f64,
    /// Unit direction per axis (x, y, z, e) relative to `length`.
    unit: [f64; 4],
    nominal: f64,
    accel: f64,
    entry_max: f64,
    entry: f64,
}

/// Estimates `lines` (parse errors count as lines that take no time).
pub fn estimate<E>(lines: &[Result<Line, E>], limits: &MachineLimits) -> Estimate {
    let max_feed = [
        limits.max_feedrate_x_mm_s,
        limits.max_feedrate_y_mm_s,
        limits.max_feedrate_z_mm_s,
        limits.max_feedrate_e_mm_s,
    ];
    let max_accel = [
        limits.max_acceleration_x_mm_s2,
        limits.max_acceleration_y_mm_s2,
        limits.max_acceleration_z_mm_s2,
        limits.max_acceleration_e_mm_s2,
    ];
    let jerk = [limits.max_jerk_xy_mm_s, limits.max_jerk_xy_mm_s, limits.max_jerk_z_mm_s, limits.max_jerk_e_mm_s];
    let mut pos = [0.0f64; 4];
    let (mut absolute, mut absolute_e) = (true, true);
    let mut feed = 1500.0 / 60.0;
    let mut blocks: Vec<Block> = Vec::new();
    let mut extra = vec![0.0f64; lines.len()];
    let mut filament = 0.0;
    for (index, line) in lines.iter().enumerate() {
        let Some(c) = line.as_ref().ok().and_then(|l| l.command.as_ref()) else { continue };
        match (c.letter, c.code) {
            ('G', 0 | 1) => {
                if let Some(f) = c.get('F') {
                    if f > 0.0 {
                        feed = f / 60.0;
                    }
                }
                let mut target = pos;
                for (k, axis) in ['X', 'Y', 'Z', 'E'].into_iter().enumerate() {
                    if let Some(v) = c.get(axis) {
                        let abs = if k == 3 { absolute_e } else { absolute };
                        target[k] = if abs { v } else { pos[k] + v };
                    }
                }
                let delta: [f64; 4] = std::array::from_fn(|k| target[k] - pos[k]);
                pos = target;
                filament += delta[3];
                let xyz = (delta[0] * delta[0] + delta[1] * delta[1] + delta[2] * delta[2]).sqrt();
                let length = if xyz > 1e-9 { xyz } else { delta[3].abs() };
                if length <= 1e-9 {
                    continue;
                }
                let unit: [f64; 4] = std::array::from_fn(|k| delta[k] / length);
                let mut nominal = feed;
                let extruding = delta[3] > 0.0 && xyz > 1e-9;
                let mut accel = if xyz <= 1e-9 {
                    limits.retract_acceleration_mm_s2
                } else if extruding {
                    limits.print_acceleration_mm_s2
                } else {
                    limits.travel_acceleration_mm_s2
                };
                for k in 0..4 {
                    if unit[k].abs() > 1e-12 {
                        nominal = nominal.min(max_feed[k] / unit[k].abs());
                        accel = accel.min(max_accel[k] / unit[k].abs());
                    }
                }
                // From or to a standstill the planner may jump by the jerk.
                let standstill =
                    (0..4).filter(|&k| unit[k].abs() > 1e-12).map(|k| jerk[k] / unit[k].abs()).fold(nominal, f64::min);
                let entry_max = match blocks.last() {
                    Some(prev) => junction(prev, &unit, nominal, &jerk).max(standstill.min(prev.nominal)),
                    None => standstill,
                };
                blocks.push(Block { line: index, length, unit, nominal, accel, entry_max, entry: 0.0 });
            }
            ('G', 4) => {
                extra[index] = c.get('S').unwrap_or(0.0) + c.get('P').unwrap_or(0.0) / 1000.0;
            }
            ('G', 90) => (absolute, absolute_e) = (true, true),
            ('G', 91) => (absolute, absolute_e) = (false, false),
            ('M', 82) => absolute_e = true,
            ('M', 83) => absolute_e = false,
            ('G', 92) => {
                for (k, axis) in ['X', 'Y', 'Z', 'E'].into_iter().enumerate() {
                    if let Some(v) = c.get(axis) {
                        pos[k] = v;
                    }
                }
            }
            _ => {}
        }
    }
    plan_speeds(&mut blocks);
    let mut move_time = vec![0.0f64; lines.len()];
    for (i, b) in blocks.iter().enumerate() {
        let exit = blocks.get(i + 1).map_or(0.0, |n| n.entry);
        move_time[b.line] += trapezoid_time(b.length, b.entry, exit, b.nominal, b.accel);
    }
    let mut elapsed = Vec::with_capacity(lines.len());
    let mut t = 0.0;
    for i in 0..lines.len() {
        t += move_time[i] + extra[i];
        elapsed.push(t);
    }
    Estimate { total_s: t, elapsed_s: elapsed, filament_mm: filament }
}

/// Highest speed at the junction into a block going `unit` at `nominal`
/// such that no axis changes speed by more than its jerk.
fn junction(prev: &Block, unit: &[f64; 4], nominal: f64, jerk: &[f64; 4]) -> f64 {
    let v = prev.nominal.min(nominal);
    let mut factor: f64 = 1.0;
    for k in 0..4 {
        let jump = (unit[k] - prev.unit[k]).abs() * v;
        if jump > jerk[k] {
            factor = factor.min(jerk[k] / jump);
        }
    }
    v * factor
}

fn plan_speeds(blocks: &mut [Block]) {
    let n = blocks.len();
    // Backward: each block must be able to slow to the next one's entry.
    let mut next_entry = 0.0f64;
    for i in (0..n).rev() {
        let b = &mut blocks[i];
        b.entry = b.entry_max.min((next_entry * next_entry + 2.0 * b.accel * b.length).sqrt());
        next_entry = b.entry;
    }
    // Forward: each block can only reach what it can accelerate to.
    for i in 0..n.saturating_sub(1) {
        let reach = (blocks[i].entry.powi(2) + 2.0 * blocks[i].accel * blocks[i].length).sqrt();
        let next = &mut blocks[i + 1];
        next.entry = next.entry.min(reach).min(next.nominal);
    }
}

/// Time to cover `length` entering at `v0`, leaving at `v1`, cruising at most at `vmax`.
pub fn trapezoid_time(length: f64, v0: f64, v1: f64, vmax: f64, accel: f64) -> f64 {
    let v0 = v0.min(vmax);
    let v1 = v1.min(vmax);
    let accel_dist = (vmax * vmax - v0 * v0) / (2.0 * accel);
    let decel_dist = (vmax * vmax - v1 * v1) / (2.0 * accel);
    if accel_dist + decel_dist <= length {
        (vmax - v0) / accel + (vmax - v1) / accel + (length - accel_dist - decel_dist) / vmax
    } else {
        let peak = ((2.0 * accel * length + v0 * v0 + v1 * v1) / 2.0).sqrt().max(v0.max(v1));
        (peak - v0) / accel + (peak - v1) / accel
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reader::parse;

    fn limits() -> MachineLimits {
        MachineLimits {
            max_feedrate_x_mm_s: 200.0,
            max_feedrate_y_mm_s: 200.0,
            max_feedrate_z_mm_s: 12.0,
            max_feedrate_e_mm_s: 120.0,
            max_acceleration_x_mm_s2: 1000.0,
            max_acceleration_y_mm_s2: 1000.0,
            max_acceleration_z_mm_s2: 200.0,
            max_acceleration_e_mm_s2: 5000.0,
            print_acceleration_mm_s2: 1000.0,
            retract_acceleration_mm_s2: 1000.0,
            travel_acceleration_mm_s2: 1000.0,
            max_jerk_xy_mm_s: 0.0,
            max_jerk_z_mm_s: 0.0,
            max_jerk_e_mm_s: 0.0,
        }
    }

    #[test]
    fn one_long_move_is_a_trapezoid() {
        // 100 mm at 50 mm/s with 1000 mm/s²: 0.05 s up, 0.05 s down, 97.5 mm cruising.
        let program = parse("G1 X100 F3000");
        let e = estimate(&program, &limits());
        let expected = 0.1 + 97.5 / 50.0;
        assert!((e.total_s - expected).abs() < 1e-9, "{}", e.total_s);
    }

    #[test]
    fn a_short_move_never_cruises_and_straight_junctions_keep_speed() {
        let e = estimate(&parse("G1 X1 F6000"), &limits());
        // Triangle: peak sqrt(a L) = 31.6 mm/s, t = 2 sqrt(L/a).
        assert!((e.total_s - 2.0 * (1.0f64 / 1000.0).sqrt()).abs() < 1e-9);
        let split = estimate(&parse("G1 X50 F3000\nG1 X100"), &limits());
        let whole = estimate(&parse("G1 X100 F3000"), &limits());
        assert!((split.total_s - whole.total_s).abs() < 1e-9, "collinear moves join at full speed");
        let corner = estimate(&parse("G1 X50 F3000\nG1 Y50"), &limits());
        assert!(corner.total_s > whole.total_s, "a right angle with zero jerk stops");
    }

    #[test]
    fn relative_extrusion_and_dwell() {
        let e = estimate(&parse("M83\nG1 X10 E1 F600\nG1 E-0.5 F1800\nG1 E0.5\nG4 S2"), &limits());
        assert!((e.filament_mm - 1.0).abs() < 1e-12);
        assert!(e.total_s > 2.0 + 10.0 / 10.0);
        assert_eq!(e.elapsed_s.len(), 5);
        assert!(e.elapsed_s.windows(2).all(|w| w[0] <= w[1]));
    }
}
