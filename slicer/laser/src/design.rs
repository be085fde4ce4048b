//! The two pieces: tiles laid on the sheet, bridges at every vertex, frames.
use dualtile_geom::{DAffine2, Join, Point, Polygon, Region};
use dualtile_tiling::{TileKind, Tiling};
use serde::Serialize;

use dualtile_pattern::BorderIslands;

use crate::topology::Patch;
use crate::{LaserError, MAX_TILES, PieceKind};

/// Each leg of a bridge runs this many bridge widths from the vertex into its tile.
pub const BRIDGE_LEG_WIDTHS: f64 = 1.5;
/// Chord error of the bridges' round ends (mm).
pub const BRIDGE_ARC_ERROR_MM: f64 = 0.005;
/// Bridges are made this much wider than asked, so that the chords of their
/// round ends and of the kerf offset, and the boolean grid, never make a bridge
/// come out narrower than asked.
pub const BRIDGE_ALLOWANCE_MM: f64 = 0.02;

/// How far inside the frames (in bridge widths) clipped tiles are checked for parts too thin to cut.
pub const FRAME_BAND_BRIDGES: f64 = 3.0;

/// With clipped borders, the parts of either piece near the frames that are thinner than a bridge once cut: the
/// hollow's narrower than a bridge plus a kerf on each side (the beam takes the kerf from the hollow side), the
/// solid's narrower than a bridge. An opening (shrink, then grow back by the same radius) keeps exactly the parts
/// a disc that wide reaches, so what it takes away within `band` changes sides. Elsewhere the design stands: the
/// bridges there are made wide enough and the tiles are the tiling's.
fn clean_near_frames(solid: &Region, sheet: &Region, band: &Region, bridge: f64, kerf: f64) -> Region {
    let join = Join::Round { max_error_mm: BRIDGE_ARC_ERROR_MM };
    let open = |r: &Region, radius: f64| r.offset(-radius, join).offset(radius, join);
    let hollow = sheet.difference(solid);
    let thin_hollow = hollow.difference(&open(&hollow, bridge / 2.0 + kerf)).intersection(band);
    let solid = solid.union(&thin_hollow);
    let thin_solid = solid.difference(&open(&solid, bridge / 2.0)).intersection(band);
    solid.difference(&thin_solid)
}

/// A bridge at a tiling vertex, joining two tiles of one kind.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Bridge {
    /// Where, in sheet coordinates (mm).
    pub at: [f64; 2],
    pub joins: PieceKind,
    /// Width of material through the vertex after the kerf, measured on the cut paths.
    pub width_mm: f64,
}

/// The pieces before and after the kerf.
#[derive(Debug, Clone)]
pub struct Design {
    pub placement: DAffine2,
    /// The solid piece at its nominal size: the cuts run half a kerf outside it.
    pub solid_nominal: Region,
    pub solid_actual: Region,
    pub hollow_actual: Region,
    pub bridges: Vec<Bridge>,
    pub merged_scraps: usize,
    /// Clipped tiles the frames cut loose or too thin, given to the other piece.
    pub dropped_at_frames: usize,
    /// The solid piece as designed, before crumbs were moved.
    pub designed: Region,
}

fn rect(min: Point, max: Point) -> Polygon {
    Polygon::from_points_unchecked(vec![min, Point::new(max.x, min.y), max, Point::new(min.x, max.y)])
}

/// A stadium around the segment a–b, `radius` wide on each side.
fn stadium(a: Point, b: Point, radius: f64) -> Polygon {
    let d = (b - a).try_normalize().unwrap_or(Point::X);
    let n = d.perp();
    // Enough segments that the chord error stays below BRIDGE_ARC_ERROR_MM.
    let steps = ((std::f64::consts::PI / (2.0 * (1.0 - BRIDGE_ARC_ERROR_MM / radius).clamp(-1.0, 1.0).acos())).ceil()
        as usize)
        .clamp(4, 64);
    let mut pts = Vec::with_capacity(2 * steps + 2);
    for (centre, from) in [(b, -n), (a, n)] {
        for k in 0..=steps {
            let t = std::f64::consts::PI * k as f64 / steps as f64;
            let (s, c) = t.sin_cos();
            // Rotate `from` counter-clockwise by t: around b from −n through d to n, then around a.
            let dir = from * c + from.perp() * s;
            pts.push(centre + dir * radius);
        }
    }
    Polygon::from_points_unchecked(pts)
}

/// Directions tried for a bridge leg.
const LEG_DIRECTIONS: usize = 72;
/// Points sampled along a candidate leg.
const LEG_SAMPLES: usize = 12;

/// The direction from a tile's corner into the tile along which a leg of
/// length `reach` stays inside it the most: near a corner a tile may be a
/// sliver or a zero-width spike, so the corner's bisector is not enough.
fn into_tile(polygon: &Polygon, corner: usize, reach: f64) -> Point {
    let points = polygon.points();
    let n = points.len();
    let v = points[corner];
    let along = |step: isize| {
        let mut i = corner as isize;
        for _ in 0..n {
            i = (i + step).rem_euclid(n as isize);
            if points[i as usize].distance(v) >= 0.5 * reach {
                break;
            }
        }
        (points[i as usize] - v).normalize_or_zero()
    };
    let bisector = (along(1) + along(-1)).normalize_or_zero();
    let mut best = (f64::NEG_INFINITY, Point::X);
    for k in 0..LEG_DIRECTIONS {
        let u = Point::from_angle(std::f64::consts::TAU * k as f64 / LEG_DIRECTIONS as f64);
        let inside = (1..=LEG_SAMPLES)
            .filter(|&j| polygon.contains(v + u * (reach * j as f64 / LEG_SAMPLES as f64)))
            .count() as f64;
        // Far samples count most: the leg must end in the tile's body.
        let end_inside = if polygon.contains(v + u * reach) { LEG_SAMPLES as f64 } else { 0.0 };
        let score = inside + end_inside + 0.01 * u.dot(bisector);
        if score > best.0 {
            best = (score, u);
        }
    }
    best.1
}

/// A patch of the tiling around its centre at one scale, 2-coloured, with the turn that makes its chains run up.
struct Layout {
    period: Vec<(TileKind, Polygon)>,
    /// Centre of the period's box (tiling coordinates after scale).
    centre: Point,
    patch: Patch,
    colour: Vec<Option<bool>>,
    /// Vertices of this colour bridge solids.
    solid_colour: bool,
    /// The turn (radians) that makes the solid chains run up the sheet.
    angle: f64,
}

impl Layout {
    /// Every tile within `radius` of the period's centre (plus its vertices a period further out).
    fn new(tiling: &Tiling, scale: f64, radius: f64) -> Result<Self, LaserError> {
        let s = DAffine2::from_scale(Point::splat(scale));
        let period: Vec<(TileKind, Polygon)> =
            tiling.period_polygons().into_iter().map(|(k, p)| (k, p.transformed(s))).collect();
        let [a, b] = tiling.lattice().map(|v| v * scale);
        let period_box = period.iter().fold(dualtile_geom::BoundingBox::EMPTY, |bb, (_, p)| bb.union(p.bbox()));
        let centre = period_box.center();
        let extent = period_box.diagonal();
        // Smallest stretch of the lattice map, to bound the indices that reach `radius`.
        let (aa, bb, ab) = (a.dot(a), b.dot(b), a.dot(b));
        let tr = aa + bb;
        let det = (aa * bb - ab * ab).max(0.0);
        let sigma_min = (0.5 * (tr - (tr * tr - 4.0 * det).max(0.0).sqrt())).max(0.0).sqrt();
        if sigma_min <= 0.0 {
            return Err(LaserError::NotCheckerboard { x: 0.0, y: 0.0, why: "the lattice is degenerate" });
        }
        let n = ((radius + extent) / sigma_min).ceil() as i64 + 2;
        let estimate = ((2 * n + 1) * (2 * n + 1)) as usize * period.len();
        if estimate > 8 * MAX_TILES {
            return Err(LaserError::TooManyTiles { count: estimate, max: MAX_TILES });
        }
        let vertices: Vec<Point> = tiling.tiling_vertices.iter().map(|&[x, y]| Point::new(x, y) * scale).collect();
        let mut tiles = Vec::new();
        let mut verts = Vec::new();
        for i in -n..=n {
            for j in -n..=n {
                let offset = a * i as f64 + b * j as f64;
                if (offset).length() > radius + 2.0 * extent {
                    continue;
                }
                verts.extend(vertices.iter().map(|v| *v + offset));
                if offset.length() <= radius + extent {
                    for (kind, poly) in &period {
                        tiles.push((*kind, poly.points().iter().map(|p| *p + offset).collect::<Vec<_>>()));
                    }
                }
            }
        }
        if tiles.len() > MAX_TILES {
            return Err(LaserError::TooManyTiles { count: tiles.len(), max: MAX_TILES });
        }
        let patch = Patch::new(tiles, verts);
        let colour = patch.colour_vertices().map_err(|p| LaserError::NotCheckerboard {
            x: p.x,
            y: p.y,
            why: "its vertex graph is not bipartite",
        })?;

        // The solid tile nearest the centre starts the chain walks.
        let start = (0..patch.tiles.len())
            .filter(|&t| patch.tiles[t].kind == TileKind::Solid && patch.tiles[t].corners.len() == 4)
            .min_by(|&x, &y| {
                patch.corner_centre(x).distance(centre).total_cmp(&patch.corner_centre(y).distance(centre))
            })
            .ok_or(LaserError::NotCheckerboard { x: centre.x, y: centre.y, why: "no four-cornered solid tile" })?;
        // Option o: vertices coloured o bridge solids. Four steps along a chain
        // come back to a translate of the start (periods hold one or two solids).
        let mut best: Option<(bool, Point)> = None;
        for o in [false, true] {
            let walk = patch.walk_chain(start, TileKind::Solid, 4, |v| colour[v] == Some(o));
            let Some(walk) = walk else { continue };
            let d = patch.corner_centre(walk[4]) - patch.corner_centre(walk[0]);
            if d.length() > 1e-6 && best.is_none_or(|(_, bd)| d.length() < bd.length()) {
                best = Some((o, d));
            }
        }
        let Some((solid_colour, direction)) = best else {
            let c = patch.corner_centre(start);
            return Err(LaserError::NotCheckerboard { x: c.x, y: c.y, why: "no chain of solid tiles runs through it" });
        };
        let angle = std::f64::consts::FRAC_PI_2 - direction.y.atan2(direction.x);
        Ok(Self { period, centre, patch, colour, solid_colour, angle })
    }
}

/// The diagonal of one period's bounding box at scale 1.
fn period_extent(tiling: &Tiling) -> f64 {
    let b = tiling.period_polygons().iter().fold(dualtile_geom::BoundingBox::EMPTY, |bb, (_, p)| bb.union(p.bbox()));
    b.diagonal()
}

/// The scale for [`crate::LaserOptions::scale`] at which about `n` solid tiles of `tiling` have their centroid on
/// a `w`×`h` mm sheet, placed as [`crate::LaserJob::plan`] places it; with the count at that scale.
pub fn scale_for_tiles(tiling: &Tiling, [w, h]: [f64; 2], n: usize) -> Result<(f64, usize), LaserError> {
    if !(1..=MAX_TILES).contains(&n) {
        return Err(LaserError::BadOption { field: "tiles", expected: format!("1 to {MAX_TILES}"), got: n as f64 });
    }
    for (field, v) in [("sheet width", w), ("sheet height", h)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(LaserError::BadOption { field, expected: "a positive number of mm".into(), got: v });
        }
    }
    // The turn does not depend on the scale: a few periods around the centre find it.
    let probe = Layout::new(tiling, 1.0, 3.0 * period_extent(tiling))?;
    let sites: Vec<Point> =
        probe.period.iter().filter(|(k, _)| *k == TileKind::Solid).map(|(_, p)| p.centroid()).collect();
    let sheet = Region::from_polygon(&rect(Point::ZERO, Point::new(w, h)));
    let placement = |s: f64| {
        DAffine2::from_translation(Point::new(w, h) * 0.5)
            * DAffine2::from_angle(probe.angle)
            * DAffine2::from_translation(-probe.centre * s)
            * DAffine2::from_scale(Point::splat(s))
    };
    dualtile_geom::scale_for_count(tiling.lattice(), &sites, &sheet, n, placement).ok_or(LaserError::NotCheckerboard {
        x: 0.0,
        y: 0.0,
        why: "the tiling has no solid tiles or a degenerate lattice",
    })
}

impl Design {
    pub fn new(
        tiling: &Tiling,
        scale: f64,
        [w, h]: [f64; 2],
        frame: f64,
        kerf: f64,
        bridge: f64,
        border: BorderIslands,
    ) -> Result<Self, LaserError> {
        let s = DAffine2::from_scale(Point::splat(scale));
        let radius = 0.5 * w.hypot(h) + 2.0 * period_extent(tiling) * scale;
        let Layout { period, centre, patch, colour, solid_colour, angle } = Layout::new(tiling, scale, radius)?;
        // Turn the chains to run up the sheet, the pattern's centre on the sheet's.
        let placement = DAffine2::from_translation(Point::new(w, h) * 0.5)
            * DAffine2::from_angle(angle)
            * DAffine2::from_translation(-centre);

        let turned_box = period.iter().fold(dualtile_geom::BoundingBox::EMPTY, |bb, (_, p)| {
            bb.union(p.transformed(DAffine2::from_angle(angle)).bbox())
        });
        let need = turned_box.size();
        if w - 2.0 * frame < need.x || h - 2.0 * frame < need.y {
            return Err(LaserError::SheetTooSmall {
                sheet_w: w,
                sheet_h: h,
                frame,
                need_w: need.x + 2.0 * frame,
                need_h: need.y + 2.0 * frame,
            });
        }

        let sheet = Region::from_polygon(&rect(Point::ZERO, Point::new(w, h)));
        // Solid border islands: tiles within `margin` of a frame join that frame whole, so every chain
        // meets its frame with a whole tile and no bridge reaches into a frame. Clipped: every tile keeps its
        // kind and the frames cut it; see `clean_near_frames` for what is then too thin to keep.
        let margin = 2.0 * bridge + 2.0 * kerf + 0.5;
        let solid_frames = [
            (Point::ZERO, Point::new(w, frame)),
            (Point::ZERO, Point::new(frame, h)),
            (Point::new(w - frame, 0.0), Point::new(w, h)),
        ];
        let hollow_frame = (Point::new(0.0, h - frame), Point::new(w, h));
        let near = |pts: &[Point], (lo, hi): (Point, Point)| {
            let (lo, hi) = (lo - Point::splat(margin), hi + Point::splat(margin));
            pts.iter().any(|p| p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y)
        };
        let sheet_box = dualtile_geom::BoundingBox { min: Point::ZERO, max: Point::new(w, h) };
        let placed: Vec<Polygon> = patch
            .tiles
            .iter()
            .map(|t| Polygon::from_points_unchecked(t.points.iter().map(|p| placement.transform_point2(*p)).collect()))
            .collect();
        let label: Vec<Option<TileKind>> = placed
            .iter()
            .zip(&patch.tiles)
            .map(|(poly, tile)| {
                let pts = poly.points();
                let bbox = poly.bbox();
                if !bbox.overlaps(&sheet_box) {
                    None
                } else if border == BorderIslands::Clip {
                    Some(tile.kind)
                } else if solid_frames.iter().any(|&f| near(pts, f)) {
                    Some(TileKind::Solid)
                } else if near(pts, hollow_frame) {
                    Some(TileKind::Hollow)
                } else {
                    Some(tile.kind)
                }
            })
            .collect();

        let mut solid_caps = Vec::new();
        let mut hollow_caps = Vec::new();
        let mut bridges = Vec::new();
        for (v, c) in colour.iter().enumerate() {
            let Some(c) = *c else { continue };
            let kind = if c == solid_colour { TileKind::Solid } else { TileKind::Hollow };
            let (Some(pair), Some(other)) = (patch.pair(v, kind), patch.pair(v, other_kind(kind))) else { continue };
            let l = |t: usize| label[t];
            // Only where labels still alternate do the two pairs touch at a point alone.
            let (lp, lo) = (l(pair[0]), l(other[0]));
            if lp.is_none() || lo.is_none() || lp != l(pair[1]) || lo != l(other[1]) || lp == lo {
                continue;
            }
            let joins = lp.expect("checked above");
            let at = placement.transform_point2(patch.vertices[v]);
            // The nominal solid piece keeps its bridges as designed; the hollow
            // ones lose a kerf on each side.
            let width = BRIDGE_ALLOWANCE_MM + if joins == TileKind::Solid { bridge } else { bridge + 2.0 * kerf };
            let leg = BRIDGE_LEG_WIDTHS * bridge + kerf;
            let mut caps = Vec::new();
            for &t in &pair {
                let tile = &patch.tiles[t];
                let &(corner, _) =
                    tile.corners.iter().find(|&&(_, id)| id == v).expect("incident tiles have the corner");
                let u = into_tile(&placed[t], corner, leg);
                caps.push(stadium(at, at + u * leg, width / 2.0));
            }
            if joins == TileKind::Solid {
                solid_caps.extend(caps);
            } else {
                hollow_caps.extend(caps);
            }
            bridges.push(Bridge { at: [at.x, at.y], joins: joins.into(), width_mm: width });
        }

        let solid_tiles: Vec<Polygon> = placed
            .iter()
            .zip(&label)
            .filter(|(_, l)| **l == Some(TileKind::Solid))
            .map(|(poly, _)| poly.clone())
            .collect();
        let frames: Vec<Polygon> = solid_frames.iter().map(|&(lo, hi)| rect(lo, hi)).collect();
        let top = Region::from_polygon(&rect(hollow_frame.0, hollow_frame.1)).difference(&Region::union_of(&frames));
        let mut solid = Region::union_of(&solid_tiles)
            .union(&Region::union_of(&solid_caps))
            .difference(&Region::union_of(&hollow_caps))
            .union(&Region::union_of(&frames))
            .difference(&top)
            .intersection(&sheet);

        let interior = rect(Point::splat(frame), Point::new(w - frame, h - frame));
        let grow = Join::Round { max_error_mm: BRIDGE_ARC_ERROR_MM };
        if border == BorderIslands::Clip {
            let band = sheet.difference(&Region::from_polygon(&interior).offset(-FRAME_BAND_BRIDGES * bridge, grow));
            solid = clean_near_frames(&solid, &sheet, &band, bridge, kerf);
        }

        // Crumbs: a solid part cut off from the solid frame goes to the hollow
        // piece; a hollow part the kerf cuts off from the hollow frame is
        // merged into the solid piece (it is too thin to keep anyway). With
        // clipped borders these are also the tiles the frames cut loose.
        let solid_anchor = Point::new(w / 2.0, frame / 2.0);
        let hollow_anchor = Point::new(w / 2.0, h - frame / 2.0);
        let near_frame = |part: &dualtile_geom::PolygonWithHoles| {
            let b = part.outer.bbox();
            let m = frame + FRAME_BAND_BRIDGES * bridge;
            b.min.x < m || b.min.y < m || b.max.x > w - m || b.max.y > h - m
        };
        let mut merged_scraps = 0;
        let mut dropped_at_frames = 0;
        let designed = solid.clone();
        let (keep, loose): (Vec<_>, Vec<_>) =
            std::mem::take(&mut solid.parts).into_iter().partition(|p| p.contains(solid_anchor));
        solid.parts = keep;
        dropped_at_frames += loose.iter().filter(|p| border == BorderIslands::Clip && near_frame(p)).count();
        let mut hollow;
        loop {
            let kerfed = if kerf > 0.0 { solid.offset(kerf, grow).intersection(&sheet) } else { solid.clone() };
            hollow = sheet.difference(&kerfed);
            let (keep, crumbs): (Vec<_>, Vec<_>) =
                std::mem::take(&mut hollow.parts).into_iter().partition(|p| p.contains(hollow_anchor));
            hollow.parts = keep;
            if crumbs.is_empty() {
                break;
            }
            let at_frames = crumbs.iter().filter(|p| border == BorderIslands::Clip && near_frame(p)).count();
            dropped_at_frames += at_frames;
            merged_scraps += crumbs.len() - at_frames;
            let crumbs = Region { parts: crumbs }.offset(1.5 * kerf.max(0.01), grow).intersection(&sheet);
            solid = solid.union(&crumbs);
        }
        // A bridge is one where its vertex ended up in its kind's piece, inside the frames.
        let bridges = bridges
            .into_iter()
            .filter(|b| {
                let at = Point::new(b.at[0], b.at[1]);
                let piece = if b.joins == PieceKind::Solid { &solid } else { &hollow };
                interior.contains(at) && piece.contains(at)
            })
            .collect();
        Ok(Self {
            placement: placement * s,
            solid_actual: solid.clone(),
            solid_nominal: solid,
            hollow_actual: hollow,
            bridges,
            merged_scraps,
            dropped_at_frames,
            designed,
        })
    }
}

fn other_kind(kind: TileKind) -> TileKind {
    match kind {
        TileKind::Solid => TileKind::Hollow,
        TileKind::Hollow => TileKind::Solid,
    }
}
