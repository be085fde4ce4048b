//! Colours of the previews: two tones per tile kind, chosen so that tiles of
//! one kind that touch never share a tone, and a dark outline.
//!
//! In a dihedral tiling every arc is shared by a solid and a hollow tile
//! (see [`crate::rules`]), so two tiles of one kind meet only at tiling
//! vertices. Drawn in one flat colour, the hollow tiles around a vertex merge
//! into one field and no single dog can be seen. Which tiles touch is taken
//! from the geometry given, not from a parity rule of the lattice: the tones
//! are a two-colouring of the touching graph ([`two_colour`]). That graph is
//! bipartite for the four rules (each tile meets one tile of its kind across
//! each of its four vertices, in a checkerboard), which the tests check on
//! every rule; where a drawing has an odd cycle, the number of touching pairs
//! left in one tone is reported rather than hidden.
//!
//! The palette keeps kinds apart by lightness (dark teals against light
//! sands), which survives every kind of colour blindness and greyscale; the
//! two tones of one kind differ by lightness too. Tiling vertices and source
//! outlines are Okabe–Ito vermilion.
use std::collections::VecDeque;

use dualtile_geom::point_segment_distance as segment_distance;
use dualtile_geom::raster::Rgba;
use dualtile_geom::{BoundingBox, Point, Polygon};

use crate::rules::TileKind;

/// Solid tiles: a dark and a medium teal.
pub const SOLID_TONES: [Rgba; 2] = [[0x1f, 0x4e, 0x5f, 0xff], [0x3d, 0x85, 0x91, 0xff]];
/// Hollow tiles: a light and a deeper sand.
pub const HOLLOW_TONES: [Rgba; 2] = [[0xf6, 0xe2, 0xb8, 0xff], [0xdc, 0xb0, 0x6e, 0xff]];
/// Tile outlines: near-black slate, darker than either teal.
pub const OUTLINE_RGBA: Rgba = [0x14, 0x1e, 0x24, 0xff];
/// Tiling vertices (and connectors): vermilion.
pub const VERTEX_RGBA: Rgba = [0xd5, 0x5e, 0x00, 0xff];
/// A source shape's outline drawn over the tile it became (fidelity.png).
pub const SOURCE_RGBA: Rgba = [0xd5, 0x5e, 0x00, 0xff];

/// The colour of tone `tone` (0 or 1) of `kind`.
pub fn tone_rgba(kind: TileKind, tone: u8) -> Rgba {
    let tones = if kind == TileKind::Solid { SOLID_TONES } else { HOLLOW_TONES };
    tones[usize::from(tone & 1)]
}

/// `#rrggbb` of a colour, for SVG.
pub fn hex(c: Rgba) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// A tone (0 or 1) for each tile, and how many touching pairs share one.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Colouring {
    pub tones: Vec<u8>,
    /// Pairs of the graph whose two tiles got the same tone: 0 unless the graph has an odd cycle.
    pub conflicts: usize,
}

/// Two-colours the graph on `n` tiles whose edges are `pairs`: breadth first
/// from the lowest index of each component, each tile taking the tone that
/// clashes with fewer of its already coloured neighbours (the other tone than
/// the tile it was reached from, on a bipartite graph: then no pair clashes).
pub fn two_colour(n: usize, pairs: &[(usize, usize)]) -> Colouring {
    let mut adjacent = vec![Vec::new(); n];
    for &(a, b) in pairs {
        if a != b && a < n && b < n {
            adjacent[a].push(b);
            adjacent[b].push(a);
        }
    }
    let mut tones: Vec<Option<u8>> = vec![None; n];
    let mut queue = VecDeque::new();
    for start in 0..n {
        if tones[start].is_some() {
            continue;
        }
        tones[start] = Some(0);
        queue.push_back(start);
        while let Some(t) = queue.pop_front() {
            for &u in &adjacent[t] {
                if tones[u].is_some() {
                    continue;
                }
                let clashes = |tone: u8| adjacent[u].iter().filter(|&&v| tones[v] == Some(tone)).count();
                let parent = tones[t].unwrap_or(0);
                let (other, same) = (1 - parent, parent);
                tones[u] = Some(if clashes(other) <= clashes(same) { other } else { same });
                queue.push_back(u);
            }
        }
    }
    let tones: Vec<u8> = tones.into_iter().map(|t| t.unwrap_or(0)).collect();
    let conflicts = pairs.iter().filter(|&&(a, b)| a != b && a < n && b < n && tones[a] == tones[b]).count();
    Colouring { tones, conflicts }
}

/// Whether `a` and `b` come within `reach` of each other: a shared vertex or
/// edge. Only the points and edges inside both boxes (grown by `reach`) are
/// compared, so two tiles meeting at a corner cost a handful of distances.
pub fn touch(a: &Polygon, b: &Polygon, reach: f64) -> bool {
    let (ba, bb) = (a.bbox().expanded(reach), b.bbox().expanded(reach));
    let common = BoundingBox { min: ba.min.max(bb.min), max: ba.max.min(bb.max) };
    if common.min.x > common.max.x || common.min.y > common.max.y {
        return false;
    }
    let near = |p: &Polygon, q: &Polygon| {
        let points: Vec<Point> = p.points().iter().copied().filter(|v| common.contains(*v)).collect();
        !points.is_empty()
            && q.edges().any(|(s, e)| {
                BoundingBox::from_points([&s, &e]).expanded(reach).overlaps(&common)
                    && points.iter().any(|v| segment_distance(*v, s, e) <= reach)
            })
    };
    near(a, b) || near(b, a)
}

/// Pairs of `tiles` that [`touch`] within `reach`.
pub fn touching_pairs(tiles: &[Polygon], reach: f64) -> Vec<(usize, usize)> {
    let boxes: Vec<BoundingBox> = tiles.iter().map(|t| t.bbox().expanded(reach)).collect();
    let mut pairs = Vec::new();
    for i in 0..tiles.len() {
        for j in i + 1..tiles.len() {
            if boxes[i].overlaps(&boxes[j]) && touch(&tiles[i], &tiles[j], reach) {
                pairs.push((i, j));
            }
        }
    }
    pairs
}

/// Pairs of `islands` that meet at one of `sites`, for islands that no
/// longer touch because material was grown between them (a pattern's
/// connectors at the tiling vertices): around each site, the islands within
/// twice the nearest one's distance, and no farther than `max_reach`.
pub fn pairs_around_sites(islands: &[Polygon], sites: &[(Point, f64)]) -> Vec<(usize, usize)> {
    let boxes: Vec<BoundingBox> = islands.iter().map(Polygon::bbox).collect();
    let mut pairs = Vec::new();
    for &(site, max_reach) in sites {
        let near: Vec<(usize, f64)> = boxes
            .iter()
            .enumerate()
            .filter(|(_, b)| b.expanded(max_reach).contains(site))
            .map(|(i, _)| {
                let d = if islands[i].contains(site) { 0.0 } else { islands[i].boundary_distance(site) };
                (i, d)
            })
            .filter(|&(_, d)| d <= max_reach)
            .collect();
        let Some(nearest) = near.iter().map(|&(_, d)| d).reduce(f64::min) else { continue };
        let limit = 2.0 * nearest + 1e-6 * max_reach;
        let meeting: Vec<usize> = near.iter().filter(|&&(_, d)| d <= limit).map(|&(i, _)| i).collect();
        for (k, &a) in meeting.iter().enumerate() {
            for &b in &meeting[k + 1..] {
                let pair = (a.min(b), a.max(b));
                if !pairs.contains(&pair) {
                    pairs.push(pair);
                }
            }
        }
    }
    pairs
}

/// [`pairs_around_sites`] for sites whose connector widths are not known (a
/// panel keeps only where its connectors are): the reach around each site is
/// four times the median distance from a site to its nearest island, about
/// two connector widths, so that a site in a wide border finds nothing.
pub fn pairs_around_bare_sites(islands: &[Polygon], sites: &[Point]) -> Vec<(usize, usize)> {
    let mut nearest: Vec<f64> = sites
        .iter()
        .filter_map(|&s| {
            // Nearest boxes first; a box farther than the best distance so far cannot hold a nearer island.
            let mut order: Vec<(f64, usize)> = islands.iter().map(|p| (box_distance(&p.bbox(), s), 0)).collect();
            for (k, o) in order.iter_mut().enumerate() {
                o.1 = k;
            }
            order.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut best: Option<f64> = None;
            for (d, k) in order {
                if best.is_some_and(|b| d > b) {
                    break;
                }
                let p = &islands[k];
                let exact = if p.contains(s) { 0.0 } else { p.boundary_distance(s) };
                best = Some(best.map_or(exact, |b| b.min(exact)));
            }
            best
        })
        .collect();
    if nearest.is_empty() {
        return Vec::new();
    }
    nearest.sort_by(f64::total_cmp);
    let reach = 4.0 * nearest[nearest.len() / 2];
    let sites: Vec<(Point, f64)> = sites.iter().map(|&s| (s, reach)).collect();
    pairs_around_sites(islands, &sites)
}

/// Each palette colour's name and its share of a picture's pixels.
pub type PaletteCensus = Vec<(&'static str, f64)>;

/// What a preview's pixels are, for golden tests that must not hang on single pixels: each pixel counted
/// under the nearest of the palette's colours (white, the four tones, outline, vertex), as a share of all.
pub fn palette_census(pixels: impl IntoIterator<Item = [u8; 3]>) -> PaletteCensus {
    let palette: [(&str, Rgba); 7] = [
        ("white", [255, 255, 255, 255]),
        ("solid tone 0", SOLID_TONES[0]),
        ("solid tone 1", SOLID_TONES[1]),
        ("hollow tone 0", HOLLOW_TONES[0]),
        ("hollow tone 1", HOLLOW_TONES[1]),
        ("outline", OUTLINE_RGBA),
        ("vermilion", VERTEX_RGBA),
    ];
    let mut counts = [0usize; 7];
    let mut total = 0usize;
    for p in pixels {
        let d = |c: Rgba| (0..3).map(|k| (i32::from(p[k]) - i32::from(c[k])).pow(2)).sum::<i32>();
        let best = (0..palette.len()).min_by_key(|&k| d(palette[k].1)).unwrap_or(0);
        counts[best] += 1;
        total += 1;
    }
    palette.iter().zip(counts).map(|((name, _), n)| (*name, n as f64 / total.max(1) as f64)).collect()
}

/// [`palette_census`] of a PNG, with its width and height; `None` if the bytes are not a PNG.
pub fn png_palette_census(png: &[u8]) -> Option<(u32, u32, PaletteCensus)> {
    let pixmap = tiny_skia::Pixmap::decode_png(png).ok()?;
    let pixels = pixmap.pixels().iter().map(|p| {
        let c = p.demultiply();
        [c.red(), c.green(), c.blue()]
    });
    Some((pixmap.width(), pixmap.height(), palette_census(pixels)))
}

fn box_distance(b: &BoundingBox, p: Point) -> f64 {
    (b.min - p).max(p - b.max).max(Point::ZERO).length()
}

/// Tones of tiles that share their vertices exactly (tiles of a tiling, as
/// placed): each kind two-coloured on its own touching graph.
pub fn tones_of(tiles: &[(TileKind, Polygon)]) -> Vec<u8> {
    let polygons: Vec<Polygon> = tiles.iter().map(|(_, p)| p.clone()).collect();
    let reach = contact_reach(&polygons);
    let mut tones = vec![0; tiles.len()];
    for kind in [TileKind::Solid, TileKind::Hollow] {
        let index: Vec<usize> = (0..tiles.len()).filter(|&i| tiles[i].0 == kind).collect();
        let own: Vec<Polygon> = index.iter().map(|&i| polygons[i].clone()).collect();
        let colouring = two_colour(own.len(), &touching_pairs(&own, reach));
        for (&i, tone) in index.iter().zip(colouring.tones) {
            tones[i] = tone;
        }
    }
    tones
}

/// A tolerance for tiles that share vertices exactly: far below a pixel, far above rounding.
pub fn contact_reach(tiles: &[Polygon]) -> f64 {
    let extent = tiles.iter().fold(BoundingBox::EMPTY, |b, t| b.union(t.bbox()));
    1e-6 * extent.diagonal().max(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(x: f64, y: f64) -> Polygon {
        Polygon::from_points_unchecked(vec![
            Point::new(x, y),
            Point::new(x + 1.0, y),
            Point::new(x + 1.0, y + 1.0),
            Point::new(x, y + 1.0),
        ])
    }

    #[test]
    fn a_checkerboard_of_corner_touching_squares_gets_two_tones_with_no_clash() {
        // The black squares of a 6 × 6 board touch only at corners, like one kind of a dihedral tiling.
        let squares: Vec<Polygon> = (0..6)
            .flat_map(|i| (0..6).filter(move |j| (i + j) % 2 == 0).map(move |j| square(f64::from(i), f64::from(j))))
            .collect();
        let pairs = touching_pairs(&squares, contact_reach(&squares));
        // Interior squares meet four others; 18 squares on a 6 × 6 board make 25 corner contacts.
        assert_eq!(pairs.len(), 25);
        let c = two_colour(squares.len(), &pairs);
        assert_eq!(c.conflicts, 0);
        assert!(pairs.iter().all(|&(a, b)| c.tones[a] != c.tones[b]));
    }

    #[test]
    fn an_odd_cycle_reports_its_clash_instead_of_hiding_it() {
        let c = two_colour(3, &[(0, 1), (1, 2), (2, 0)]);
        assert_eq!(c.conflicts, 1);
        assert_eq!(two_colour(4, &[(0, 1), (1, 2), (2, 3), (3, 0)]).conflicts, 0);
    }

    #[test]
    fn islands_pulled_apart_at_a_site_are_still_neighbours() {
        // Two squares 0.4 apart diagonally around the site (1.2, 1.2); a third far away.
        let a = square(0.0, 0.0);
        let b = square(1.4, 1.4);
        let far = square(5.0, 0.0);
        let site = (Point::new(1.2, 1.2), 1.0);
        assert_eq!(pairs_around_sites(&[a.clone(), b.clone(), far.clone()], &[site]), vec![(0, 1)]);
        assert!(touching_pairs(&[a, b, far], 1e-6).is_empty(), "they do not touch any more");
    }
}
