//! One level of dissection of the node graph (for the two-domain solve in `factor/split.rs`), and AMD on a part.
//!
//! The separator is a level set of a breadth-first search from a pseudo-peripheral node (George & Liu's automatic
//! nested dissection), trimmed of nodes that touch only one side. It is used once, at the top: measured on the
//! bench's 50k-tetrahedron shell, dissecting further (to parts of 256 nodes, by these levels or by median cuts
//! along the longest axis) gave factors of 118–172 G multiply-adds against AMD's 95 G, so below the top split
//! each part is ordered by AMD. Everything here depends only on the graph and its numbering (deterministic).
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::SymbolicSparseColMatRef;
use faer::sparse::linalg::amd;

/// Of the breadth-first levels holding the middle `BALANCE_WINDOW` of a part's nodes, the smallest becomes the
/// separator: a little imbalance for a much shorter separator.
const BALANCE_WINDOW: f64 = 0.2;

/// A symmetric graph in CSR form without self loops.
#[derive(Debug, Clone, Copy)]
pub struct Graph<'a> {
    pub ptr: &'a [usize],
    pub adj: &'a [u32],
}

impl Graph<'_> {
    fn nodes(&self) -> usize {
        self.ptr.len() - 1
    }

    fn neighbours(&self, v: u32) -> &[u32] {
        &self.adj[self.ptr[v as usize]..self.ptr[v as usize + 1]]
    }
}

/// One level of dissection: `(one side, separator, other side)` of a connected graph, or `None` when the graph
/// is not connected or no breadth-first level splits it near the middle.
pub fn split(graph: &Graph<'_>) -> Option<(Vec<u32>, Vec<u32>, Vec<u32>)> {
    let mut work = Work::new(graph.nodes());
    let nodes: Vec<u32> = (0..graph.nodes() as u32).collect();
    for &v in &nodes {
        work.part[v as usize] = 1;
    }
    if work.components(graph, &nodes, 1).len() != 1 {
        return None;
    }
    let (a, separator, b) = work.bisect(graph, &nodes, 1);
    (!a.is_empty() && !b.is_empty()).then_some((a, separator, b))
}

/// `nodes` in the AMD order of the subgraph they induce.
///
/// # Errors
/// Only when AMD's workspace cannot be allocated.
pub fn amd_order(graph: &Graph<'_>, nodes: &[u32]) -> Result<Vec<u32>, String> {
    let mut work = Work::new(graph.nodes());
    work.order_by_amd(graph, nodes)?;
    Ok(work.order)
}

struct Work {
    /// The id of the part a node was last assigned to; a node is in the part being split iff it carries its id.
    part: Vec<u32>,
    /// Breadth-first level of each node in the current search.
    level: Vec<u32>,
    /// Position of a node within the leaf being handed to AMD.
    local: Vec<u32>,
    order: Vec<u32>,
}

impl Work {
    fn new(m: usize) -> Self {
        Self { part: vec![u32::MAX; m], level: vec![u32::MAX; m], local: vec![u32::MAX; m], order: Vec::new() }
    }

    /// The connected components of `nodes` (all tagged `id`), each in breadth-first order.
    fn components(&mut self, graph: &Graph<'_>, nodes: &[u32], id: u32) -> Vec<Vec<u32>> {
        const FOUND: u32 = u32::MAX - 1;
        let mut out = Vec::new();
        for &start in nodes {
            if self.level[start as usize] == FOUND {
                continue;
            }
            let mut component = vec![start];
            self.level[start as usize] = FOUND;
            let mut head = 0;
            while head < component.len() {
                let v = component[head];
                head += 1;
                for &w in graph.neighbours(v) {
                    if self.part[w as usize] == id && self.level[w as usize] != FOUND {
                        self.level[w as usize] = FOUND;
                        component.push(w);
                    }
                }
            }
            out.push(component);
        }
        for &v in nodes {
            self.level[v as usize] = u32::MAX;
        }
        out
    }

    /// Breadth-first levels from `start` within the part `id`; returns the nodes in visiting order and the first
    /// index of each level.
    fn levels(&mut self, graph: &Graph<'_>, nodes: &[u32], start: u32, id: u32) -> (Vec<u32>, Vec<usize>) {
        for &v in nodes {
            self.level[v as usize] = u32::MAX;
        }
        let mut visit = Vec::with_capacity(nodes.len());
        let mut starts = vec![0];
        visit.push(start);
        self.level[start as usize] = 0;
        let mut head = 0;
        while head < visit.len() {
            let v = visit[head];
            let lv = self.level[v as usize];
            if lv as usize + 1 > starts.len() {
                starts.push(head);
            }
            head += 1;
            for &w in graph.neighbours(v) {
                if self.part[w as usize] == id && self.level[w as usize] == u32::MAX {
                    self.level[w as usize] = lv + 1;
                    visit.push(w);
                }
            }
        }
        starts.push(visit.len());
        (visit, starts)
    }

    /// Splits a connected part into (one side, separator, other side).
    fn bisect(&mut self, graph: &Graph<'_>, nodes: &[u32], id: u32) -> (Vec<u32>, Vec<u32>, Vec<u32>) {
        // Pseudo-peripheral start: restart from the farthest node of least degree while the depth grows.
        let mut start = nodes[0];
        let (mut visit, mut starts) = self.levels(graph, nodes, start, id);
        for _ in 0..4 {
            let last = &visit[starts[starts.len() - 2]..];
            let far = *last.iter().min_by_key(|&&v| (graph.neighbours(v).len(), v)).unwrap_or(&start);
            let (v2, s2) = self.levels(graph, nodes, far, id);
            if s2.len() <= starts.len() {
                break;
            }
            start = far;
            visit = v2;
            starts = s2;
        }
        let depth = starts.len() - 1;
        let n = nodes.len() as f64;
        let (lo, hi) = ((0.5 - BALANCE_WINDOW / 2.0) * n, (0.5 + BALANCE_WINDOW / 2.0) * n);
        let mut best: Option<(usize, usize)> = None;
        for l in 1..depth.saturating_sub(1) {
            let before = starts[l] as f64;
            let through = starts[l + 1] as f64;
            if through < lo || before > hi {
                continue;
            }
            let size = starts[l + 1] - starts[l];
            if best.is_none_or(|(s, _)| size < s) {
                best = Some((size, l));
            }
        }
        let Some((_, cut)) = best else {
            return (Vec::new(), nodes.to_vec(), Vec::new());
        };
        let cut = cut as u32;
        let mut a = Vec::new();
        let mut b = Vec::new();
        let mut separator = Vec::new();
        for &v in &visit {
            let lv = self.level[v as usize];
            if lv < cut {
                a.push(v);
            } else if lv > cut {
                b.push(v);
            } else if graph.neighbours(v).iter().any(|&w| self.part[w as usize] == id && self.level[w as usize] > cut) {
                separator.push(v);
            } else {
                // Touches only the near side: it belongs there, and the separator stays short.
                a.push(v);
            }
        }
        (a, separator, b)
    }

    /// Appends `nodes` in AMD order of their induced subgraph.
    #[allow(clippy::default_trait_access)]
    fn order_by_amd(&mut self, graph: &Graph<'_>, nodes: &[u32]) -> Result<(), String> {
        let k = nodes.len();
        if k <= 2 {
            self.order.extend_from_slice(nodes);
            return Ok(());
        }
        for (i, &v) in nodes.iter().enumerate() {
            self.local[v as usize] = i as u32;
        }
        let mut col_ptr = Vec::with_capacity(k + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0u32);
        for &v in nodes {
            row_idx.push(self.local[v as usize]);
            for &w in graph.neighbours(v) {
                let lw = self.local[w as usize];
                if lw != u32::MAX && nodes.get(lw as usize) == Some(&w) {
                    row_idx.push(lw);
                }
            }
            let begin = *col_ptr.last().unwrap_or(&0) as usize;
            row_idx[begin..].sort_unstable();
            col_ptr.push(row_idx.len() as u32);
        }
        let sub = SymbolicSparseColMatRef::new_checked(k, k, &col_ptr, None, &row_idx);
        let mut perm = vec![0u32; k];
        let mut perm_inv = vec![0u32; k];
        let mut mem = MemBuffer::try_new(amd::order_scratch::<u32>(k, row_idx.len())).map_err(|e| format!("{e:?}"))?;
        amd::order(&mut perm, &mut perm_inv, sub, amd::Control::default(), MemStack::new(&mut mem))
            .map_err(|e| format!("{e:?}"))?;
        self.order.extend(perm.iter().map(|&p| nodes[p as usize]));
        for &v in nodes {
            self.local[v as usize] = u32::MAX;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 5-point graph of a `w` × `h` grid.
    fn grid(w: usize, h: usize) -> (Vec<usize>, Vec<u32>) {
        let mut ptr = vec![0];
        let mut adj = Vec::new();
        for y in 0..h {
            for x in 0..w {
                if x > 0 {
                    adj.push((y * w + x - 1) as u32);
                }
                if x + 1 < w {
                    adj.push((y * w + x + 1) as u32);
                }
                if y > 0 {
                    adj.push(((y - 1) * w + x) as u32);
                }
                if y + 1 < h {
                    adj.push(((y + 1) * w + x) as u32);
                }
                ptr.push(adj.len());
            }
        }
        (ptr, adj)
    }

    #[test]
    fn the_split_partitions_the_grid_and_its_separator_is_a_short_cut() {
        let (w, h) = (60, 40);
        let (ptr, adj) = grid(w, h);
        let graph = Graph { ptr: &ptr, adj: &adj };
        let (a, separator, b) = split(&graph).unwrap();
        let mut side = vec![0u8; w * h];
        for (part, tag) in [(&a, 1), (&separator, 2), (&b, 3)] {
            for &v in part {
                assert_eq!(side[v as usize], 0, "node {v} in two parts");
                side[v as usize] = tag;
            }
        }
        assert!(side.iter().all(|&s| s != 0), "a node in no part");
        // No edge joins the two sides, and the cut is the short way across, near the middle.
        for v in 0..w * h {
            for &n in &adj[ptr[v]..ptr[v + 1]] {
                assert!(!(side[v] == 1 && side[n as usize] == 3), "edge {v}-{n} crosses the separator");
            }
        }
        assert!(separator.len() <= h, "separator of {} nodes", separator.len());
        let (small, large) = (a.len().min(b.len()), a.len().max(b.len()));
        assert!(small * 2 >= large, "halves of {small} and {large} nodes");
        // AMD orders exactly the nodes it is given.
        let mut ordered = amd_order(&graph, &a).unwrap();
        ordered.sort_unstable();
        let mut expected = a.clone();
        expected.sort_unstable();
        assert_eq!(ordered, expected);
    }

    #[test]
    fn a_disconnected_graph_is_not_split() {
        let ptr = vec![0, 1, 2, 3, 4];
        let adj = vec![1, 0, 3, 2];
        assert!(split(&Graph { ptr: &ptr, adj: &adj }).is_none());
    }
}
