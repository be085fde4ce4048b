//! The sheet minus kerf-wide strokes along every cut path read back from
//! cut.dxf, as a pixel grid, with its connected pieces labelled.
use dualtile_geom::Point;
use tiny_skia::{LineCap, LineJoin, Paint, PathBuilder, Pixmap, Stroke, Transform};

/// A path read back from a file: mm, y up.
#[derive(Debug, Clone)]
pub struct ReadPath {
    pub layer: String,
    pub points: Vec<Point>,
    pub closed: bool,
}

impl ReadPath {
    pub fn length(&self) -> f64 {
        let open: f64 = self.points.windows(2).map(|w| w[0].distance(w[1])).sum();
        if self.closed { open + self.points[0].distance(*self.points.last().unwrap()) } else { open }
    }
}

/// Reads cut.dxf with the `dxf` crate: every LWPOLYLINE.
pub fn read_dxf(path: &std::path::Path) -> (dxf::Drawing, Vec<ReadPath>) {
    let drawing = dxf::Drawing::load_file(path).expect("cut.dxf parses");
    let mut out = Vec::new();
    for e in drawing.entities() {
        if let dxf::entities::EntityType::LwPolyline(p) = &e.specific {
            out.push(ReadPath {
                layer: e.common.layer.clone(),
                points: p.vertices.iter().map(|v| Point::new(v.x, v.y)).collect(),
                closed: p.is_closed(),
            });
        }
    }
    (drawing, out)
}

#[derive(Debug)]
pub struct Pieces {
    pub px_per_mm: f64,
    pub width: usize,
    pub height: usize,
    /// 0: cut away; k > 0: piece k.
    pub label: Vec<u32>,
    pub count: u32,
    pub sizes: Vec<usize>,
}

impl Pieces {
    /// The sheet `[0, w] × [0, h]` minus strokes `kerf` wide along `paths`.
    pub fn cut(w: f64, h: f64, kerf: f64, paths: &[ReadPath], px_per_mm: f64) -> Self {
        let (pw, ph) = ((w * px_per_mm).round() as u32, (h * px_per_mm).round() as u32);
        let mut pixmap = Pixmap::new(pw, ph).unwrap();
        pixmap.fill(tiny_skia::Color::WHITE);
        let mut paint = Paint::default();
        paint.set_color_rgba8(0, 0, 0, 255);
        paint.anti_alias = false;
        let stroke = Stroke {
            width: (kerf * px_per_mm) as f32,
            line_cap: LineCap::Round,
            line_join: LineJoin::Round,
            ..Stroke::default()
        };
        for path in paths {
            let mut b = PathBuilder::new();
            for (i, p) in path.points.iter().enumerate() {
                let (x, y) = ((p.x * px_per_mm) as f32, ((h - p.y) * px_per_mm) as f32);
                if i == 0 { b.move_to(x, y) } else { b.line_to(x, y) }
            }
            if path.closed {
                b.close();
            }
            if let Some(p) = b.finish() {
                pixmap.stroke_path(&p, &paint, &stroke, Transform::identity(), None);
            }
        }
        let (width, height) = (pw as usize, ph as usize);
        let material: Vec<bool> = pixmap.pixels().iter().map(|p| p.red() > 127).collect();
        let (label, count, sizes) = components(&material, width, height);
        Self { px_per_mm, width, height, label, count, sizes }
    }

    pub fn pixel(&self, p: Point, h: f64) -> Option<usize> {
        let (x, y) = ((p.x * self.px_per_mm).floor(), ((h - p.y) * self.px_per_mm).floor());
        (x >= 0.0 && y >= 0.0 && (x as usize) < self.width && (y as usize) < self.height)
            .then(|| y as usize * self.width + x as usize)
    }

    pub fn label_at(&self, p: Point, h: f64) -> u32 {
        self.pixel(p, h).map_or(0, |i| self.label[i])
    }

    /// Pixel distance of every pixel to the nearest cut-away pixel or the
    /// sheet edge (3-4 chamfer, in pixels).
    pub fn clearance(&self) -> Vec<f64> {
        let (w, h) = (self.width, self.height);
        let mut d = vec![f64::INFINITY; w * h];
        for (i, l) in self.label.iter().enumerate() {
            if *l == 0 {
                d[i] = 0.0;
            }
        }
        let edge = |x: usize, y: usize| (x.min(w - 1 - x).min(y).min(h - 1 - y)) as f64 + 1.0;
        for y in 0..h {
            for x in 0..w {
                let i = y * w + x;
                let mut v = d[i].min(edge(x, y));
                if x > 0 {
                    v = v.min(d[i - 1] + 1.0);
                }
                if y > 0 {
                    v = v.min(d[i - w] + 1.0);
                }
                if x > 0 && y > 0 {
                    v = v.min(d[i - w - 1] + std::f64::consts::SQRT_2);
                }
                if x + 1 < w && y > 0 {
                    v = v.min(d[i - w + 1] + std::f64::consts::SQRT_2);
                }
                d[i] = v;
            }
        }
        for y in (0..h).rev() {
            for x in (0..w).rev() {
                let i = y * w + x;
                let mut v = d[i];
                if x + 1 < w {
                    v = v.min(d[i + 1] + 1.0);
                }
                if y + 1 < h {
                    v = v.min(d[i + w] + 1.0);
                }
                if x + 1 < w && y + 1 < h {
                    v = v.min(d[i + w + 1] + std::f64::consts::SQRT_2);
                }
                if x > 0 && y + 1 < h {
                    v = v.min(d[i + w - 1] + std::f64::consts::SQRT_2);
                }
                d[i] = v;
            }
        }
        d
    }
}

/// 4-connected components of the `true` pixels.
pub fn components(material: &[bool], w: usize, h: usize) -> (Vec<u32>, u32, Vec<usize>) {
    let mut label = vec![0u32; w * h];
    let mut count = 0;
    let mut sizes = Vec::new();
    let mut stack = Vec::new();
    for start in 0..w * h {
        if !material[start] || label[start] != 0 {
            continue;
        }
        count += 1;
        let mut size = 0;
        label[start] = count;
        stack.push(start);
        while let Some(i) = stack.pop() {
            size += 1;
            let (x, y) = (i % w, i / w);
            let mut visit = |j: usize| {
                if material[j] && label[j] == 0 {
                    label[j] = count;
                    stack.push(j);
                }
            };
            if x > 0 {
                visit(i - 1);
            }
            if x + 1 < w {
                visit(i + 1);
            }
            if y > 0 {
                visit(i - w);
            }
            if y + 1 < h {
                visit(i + w);
            }
        }
        sizes.push(size);
    }
    (label, count, sizes)
}
