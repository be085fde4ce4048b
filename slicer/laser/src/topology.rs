//! The combinatorics of a dihedral tiling seen as a checkerboard.
//!
//! Every tile has four corners (tiling vertices) and every interior vertex is
//! met by two solid and two hollow tiles, alternating, the two solids opposite
//! each other. A bridge at a vertex joins either its two solids or its two
//! hollows, never both. For every tile to be joined to exactly two tiles of its
//! own kind, at opposite corners, the bridge kinds must alternate along every
//! arc (consecutive corners of a tile). That makes the choice a 2-colouring of
//! the vertex–arc graph, which is a quad grid and so bipartite: there are
//! exactly two such designs, the colour swap of each other. In either one every
//! tile is bridged at two opposite corners, so the solids form parallel chains
//! and the hollows form chains parallel to them in between. Joining all solid
//! chains to one frame and all hollow chains to another leaves two pieces.
use std::collections::{HashMap, VecDeque};

use dualtile_geom::Point;
use dualtile_tiling::TileKind;

/// Two points closer than this (mm) are the same tiling vertex: the tiling
/// pins copies' shared vertices bit-identically, so only lattice translation
/// round-off has to be absorbed.
pub const VERTEX_MATCH_MM: f64 = 1.0e-4;

/// One tile of the patch with the vertices at its corners, in ring order.
#[derive(Debug, Clone)]
pub struct PatchTile {
    pub kind: TileKind,
    pub points: Vec<Point>,
    /// (index into `points`, vertex id) for each corner, in ring order.
    pub corners: Vec<(usize, usize)>,
}

/// Tiles and vertices of a finite patch, with their incidences.
#[derive(Debug, Clone)]
pub struct Patch {
    pub tiles: Vec<PatchTile>,
    pub vertices: Vec<Point>,
    /// The tiles at each vertex.
    pub incident: Vec<Vec<usize>>,
}

/// A hash grid for matching points within [`VERTEX_MATCH_MM`].
struct VertexIndex {
    cells: HashMap<(i64, i64), Vec<usize>>,
    points: Vec<Point>,
}

impl VertexIndex {
    fn key(p: Point) -> (i64, i64) {
        ((p.x / (10.0 * VERTEX_MATCH_MM)).floor() as i64, (p.y / (10.0 * VERTEX_MATCH_MM)).floor() as i64)
    }

    fn find(&self, p: Point) -> Option<usize> {
        let (kx, ky) = Self::key(p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                if let Some(ids) = self.cells.get(&(kx + dx, ky + dy)) {
                    if let Some(&id) = ids.iter().find(|&&id| self.points[id].distance(p) <= VERTEX_MATCH_MM) {
                        return Some(id);
                    }
                }
            }
        }
        None
    }

    fn insert(&mut self, p: Point) -> usize {
        if let Some(id) = self.find(p) {
            return id;
        }
        let id = self.points.len();
        self.points.push(p);
        self.cells.entry(Self::key(p)).or_default().push(id);
        id
    }
}

impl Patch {
    pub fn new(tiles: Vec<(TileKind, Vec<Point>)>, vertices: impl IntoIterator<Item = Point>) -> Self {
        let mut index = VertexIndex { cells: HashMap::new(), points: Vec::new() };
        for v in vertices {
            index.insert(v);
        }
        let tiles: Vec<PatchTile> = tiles
            .into_iter()
            .map(|(kind, points)| {
                let mut corners: Vec<(usize, usize)> = Vec::new();
                for (i, p) in points.iter().enumerate() {
                    if let Some(id) = index.find(*p) {
                        if !corners.iter().any(|&(_, v)| v == id) {
                            corners.push((i, id));
                        }
                    }
                }
                PatchTile { kind, points, corners }
            })
            .collect();
        let mut incident = vec![Vec::new(); index.points.len()];
        for (t, tile) in tiles.iter().enumerate() {
            for &(_, v) in &tile.corners {
                incident[v].push(t);
            }
        }
        Self { tiles, vertices: index.points, incident }
    }

    /// Whether the vertex is met by two solids and two hollows (an interior vertex of the patch).
    pub fn is_full(&self, v: usize) -> bool {
        let solids = self.incident[v].iter().filter(|&&t| self.tiles[t].kind == TileKind::Solid).count();
        solids == 2 && self.incident[v].len() == 4
    }

    /// The two tiles of `kind` at vertex `v`, if it is full.
    pub fn pair(&self, v: usize, kind: TileKind) -> Option<[usize; 2]> {
        if !self.is_full(v) {
            return None;
        }
        let mut it = self.incident[v].iter().copied().filter(|&t| self.tiles[t].kind == kind);
        Some([it.next()?, it.next()?])
    }

    /// 2-colours the vertices so that consecutive corners of every
    /// four-cornered tile differ. `None` for a vertex no such tile reaches.
    /// Fails with the vertex where the graph is not bipartite.
    pub fn colour_vertices(&self) -> Result<Vec<Option<bool>>, Point> {
        let mut adjacency = vec![Vec::new(); self.vertices.len()];
        for tile in self.tiles.iter().filter(|t| t.corners.len() == 4) {
            for k in 0..4 {
                let (a, b) = (tile.corners[k].1, tile.corners[(k + 1) % 4].1);
                adjacency[a].push(b);
                adjacency[b].push(a);
            }
        }
        let mut colour: Vec<Option<bool>> = vec![None; self.vertices.len()];
        for start in 0..self.vertices.len() {
            if colour[start].is_some() || adjacency[start].is_empty() {
                continue;
            }
            colour[start] = Some(false);
            let mut queue = VecDeque::from([start]);
            while let Some(v) = queue.pop_front() {
                let c = colour[v].expect("queued vertices are coloured");
                for &w in &adjacency[v] {
                    match colour[w] {
                        None => {
                            colour[w] = Some(!c);
                            queue.push_back(w);
                        }
                        Some(cw) if cw == c => return Err(self.vertices[w]),
                        Some(_) => {}
                    }
                }
            }
        }
        Ok(colour)
    }

    /// The centroid of a tile's corners (cheap and translation-equivariant).
    pub fn corner_centre(&self, t: usize) -> Point {
        let tile = &self.tiles[t];
        tile.corners.iter().map(|&(_, v)| self.vertices[v]).sum::<Point>() / tile.corners.len().max(1) as f64
    }

    /// Walks a chain of `kind` tiles from `start` for `steps` bridges, where a
    /// vertex bridges `kind` when `bridges(v)`. Returns the tiles visited.
    pub fn walk_chain(
        &self,
        start: usize,
        kind: TileKind,
        steps: usize,
        bridges: impl Fn(usize) -> bool,
    ) -> Option<Vec<usize>> {
        let mut path = vec![start];
        let mut came_through = None;
        for _ in 0..steps {
            let t = *path.last()?;
            let exits: Vec<usize> = self.tiles[t]
                .corners
                .iter()
                .map(|&(_, v)| v)
                .filter(|&v| bridges(v) && Some(v) != came_through)
                .collect();
            let &v = exits.first()?;
            let [p, q] = self.pair(v, kind)?;
            path.push(if p == t { q } else { p });
            came_through = Some(v);
        }
        Some(path)
    }
}
