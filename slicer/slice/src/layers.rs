//! The layer stack: where each layer is, and the region the mesh covers there.
use dualtile_geom::Region;
use dualtile_mesh::Mesh;
use rayon::prelude::*;

use crate::section::{SectionReport, section};

/// One printed layer and the model's cross-section in it.
#[derive(Debug, Clone)]
pub struct Layer {
    pub index: usize,
    /// Top of the layer: where the nozzle prints it.
    pub z_mm: f64,
    pub height_mm: f64,
    /// Where the mesh was cut for it: mid-height, so a layer stands for the slab it prints.
    pub slice_z_mm: f64,
    pub region: Region,
}

/// Every layer, bottom up, and what sectioning found wrong in the mesh.
#[derive(Debug, Clone, Default)]
pub struct LayerStack {
    pub layers: Vec<Layer>,
    pub report: SectionReport,
}

/// Layer tops and heights for an object `height_mm` tall: the first layer
/// separately, then steps of `layer_height_mm` until the slabs cover the object.
pub fn layer_heights(height_mm: f64, first_layer_mm: f64, layer_height_mm: f64) -> Vec<(f64, f64)> {
    let mut out = vec![(first_layer_mm, first_layer_mm)];
    if height_mm > first_layer_mm {
        // A slab counts when its mid-plane still cuts the object.
        // Slab k (from 1) has its mid-plane at first + (k - ½) h.
        let more = (((height_mm - first_layer_mm) / layer_height_mm + 0.5).ceil() - 1.0).max(0.0) as usize;
        for k in 1..=more {
            out.push((first_layer_mm + k as f64 * layer_height_mm, layer_height_mm));
        }
    }
    out
}

/// Cuts a mesh standing on z = 0 into layers.
pub fn slice_mesh(mesh: &Mesh, first_layer_mm: f64, layer_height_mm: f64, close_gaps_mm: f64) -> LayerStack {
    let Some(bounds) = mesh.bounds() else { return LayerStack::default() };
    let heights = layer_heights(bounds.max.z, first_layer_mm, layer_height_mm);
    let planes: Vec<f64> = heights.iter().map(|&(top, h)| top - h / 2.0).collect();
    // Triangles by the planes they straddle, so each layer looks only at its own.
    let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); planes.len()];
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let zs = tri.map(|v| mesh.vertices[v as usize].z);
        let (lo, hi) = (zs[0].min(zs[1]).min(zs[2]), zs[0].max(zs[1]).max(zs[2]));
        let first = planes.partition_point(|&p| p < lo);
        let last = planes.partition_point(|&p| p < hi);
        for bucket in &mut buckets[first..last] {
            bucket.push(t as u32);
        }
    }
    let sliced: Vec<(Layer, SectionReport)> = heights
        .par_iter()
        .zip(planes.par_iter())
        .zip(buckets.par_iter())
        .enumerate()
        .map(|(index, ((&(z_mm, height_mm), &plane), triangles))| {
            let (rings, report) = section(mesh, triangles, plane, close_gaps_mm);
            let region = Region::from_even_odd(&rings);
            (Layer { index, z_mm, height_mm, slice_z_mm: plane, region }, report)
        })
        .collect();
    let mut stack = LayerStack::default();
    for (layer, report) in sliced {
        stack.report.add(&report);
        stack.layers.push(layer);
    }
    while stack.layers.last().is_some_and(|l| l.region.is_empty()) {
        stack.layers.pop();
    }
    stack
}

#[cfg(test)]
mod tests {
    use super::*;
    use dualtile_mesh::{Vec3, shapes};

    #[test]
    fn layer_count_is_height_over_layer_height() {
        assert_eq!(layer_heights(10.0, 0.2, 0.2).len(), 50);
        assert_eq!(layer_heights(10.0, 0.3, 0.3).len(), 33);
        assert_eq!(layer_heights(0.1, 0.2, 0.2).len(), 1);
    }

    #[test]
    fn cube_layers_all_have_its_area() {
        let cube = shapes::cuboid(Vec3::ZERO, Vec3::new(10.0, 20.0, 5.0));
        let stack = slice_mesh(&cube, 0.2, 0.2, 0.1);
        assert_eq!(stack.layers.len(), 25);
        for layer in &stack.layers {
            assert!((layer.region.area() - 200.0).abs() < 1e-6);
        }
        assert!((stack.layers[24].z_mm - 5.0).abs() < 1e-9);
    }

    #[test]
    fn shell_layers_have_holes() {
        let shell = shapes::sphere_shell(Vec3::new(0.0, 0.0, 10.0), 10.0, 1.2, 24, 48);
        let stack = slice_mesh(&shell, 0.2, 0.2, 0.1);
        let middle = &stack.layers[stack.layers.len() / 2];
        assert_eq!(middle.region.hole_count(), 1);
        assert_eq!(stack.report, SectionReport::default());
    }
}
