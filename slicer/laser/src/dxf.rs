//! cut.dxf: AutoCAD R2000 (AC1015) text DXF, millimetres (`$INSUNITS` = 4),
//! one layer per operation, every path an LWPOLYLINE (closed flag set for
//! closed paths).
//!
//! Written by hand because the file is small and fixed in shape: a header,
//! the tables R2000 readers insist on (LTYPE, LAYER, STYLE, APPID,
//! BLOCK_RECORD and the empty others), the model and paper space blocks, the
//! entities and the root dictionary, each object with a handle and an owner.
//! The tests read it back with the independent `dxf` crate.
use std::fmt::Write;

use dualtile_geom::BoundingBox;

use crate::paths::{CutPath, Operation};
use crate::svg::num;

/// AutoCAD colour index of each operation's layer (1 red, 5 blue, 7 black/white),
/// the colours laser drivers conventionally read as cut, score and engrave.
pub fn layer_colour(op: Operation) -> u8 {
    match op {
        Operation::Cut => 1,
        Operation::Score => 5,
        Operation::Engrave => 7,
    }
}

struct Dxf {
    out: String,
    next_handle: u32,
}

impl Dxf {
    fn pair(&mut self, code: i32, value: impl std::fmt::Display) {
        let _ = write!(self.out, "{code:>3}\n{value}\n");
    }

    fn handle(&mut self) -> String {
        let h = format!("{:X}", self.next_handle);
        self.next_handle += 1;
        h
    }

    fn table(&mut self, name: &str, entries: usize) -> String {
        let h = self.handle();
        self.pair(0, "TABLE");
        self.pair(2, name);
        self.pair(5, &h);
        self.pair(330, 0);
        self.pair(100, "AcDbSymbolTable");
        self.pair(70, entries);
        h
    }

    fn section(&mut self, name: &str) {
        self.pair(0, "SECTION");
        self.pair(2, name);
    }

    fn end_section(&mut self) {
        self.pair(0, "ENDSEC");
    }

    fn end_table(&mut self) {
        self.pair(0, "ENDTAB");
    }

    /// An x, y, z point under the group codes 10, 20, 30.
    fn point(&mut self, x: impl std::fmt::Display, y: impl std::fmt::Display, z: impl std::fmt::Display) {
        self.pair(10, x);
        self.pair(20, y);
        self.pair(30, z);
    }

    /// The common head of an entity (a block's begin and end markers count as
    /// entities too): type, a new handle, its owner, the paper-space flag and the layer.
    fn entity(&mut self, kind: &str, owner: &str, paper_space: bool, layer: &str) -> String {
        let h = self.handle();
        self.pair(0, kind);
        self.pair(5, &h);
        self.pair(330, owner);
        self.pair(100, "AcDbEntity");
        if paper_space {
            self.pair(67, 1);
        }
        self.pair(8, layer);
        h
    }

    /// A hard-owner dictionary; its entries follow as 3/350 pairs.
    fn dictionary(&mut self, handle: &str, owner: impl std::fmt::Display) {
        self.pair(0, "DICTIONARY");
        self.pair(5, handle);
        self.pair(330, owner);
        self.pair(100, "AcDbDictionary");
        self.pair(281, 1);
    }

    fn record(&mut self, kind: &str, owner: &str, subclass: &str, name: &str) -> String {
        let h = self.handle();
        self.pair(0, kind);
        self.pair(5, &h);
        self.pair(330, owner);
        self.pair(100, "AcDbSymbolTableRecord");
        self.pair(100, subclass);
        self.pair(2, name);
        h
    }
}

/// The DXF text for `paths`.
pub fn write(paths: &[CutPath]) -> String {
    let mut d = Dxf { out: String::new(), next_handle: 0x10 };
    let extent = paths.iter().fold(BoundingBox::EMPTY, |b, p| b.union(BoundingBox::from_points(&p.points)));
    let extent = if extent.is_empty() {
        BoundingBox { min: dualtile_geom::Point::ZERO, max: dualtile_geom::Point::ZERO }
    } else {
        extent
    };
    let ops: Vec<Operation> =
        Operation::ALL.into_iter().filter(|op| paths.iter().any(|p| p.operation == *op)).collect();

    // Everything but the header first: the header's $HANDSEED must exceed every handle used.
    let mut body = Dxf { out: String::new(), next_handle: d.next_handle };
    body.section("CLASSES");
    body.end_section();
    body.section("TABLES");

    body.table("VPORT", 0);
    body.end_table();

    let ltype = body.table("LTYPE", 3);
    for (name, text) in [("ByBlock", ""), ("ByLayer", ""), ("Continuous", "Solid line")] {
        body.record("LTYPE", &ltype, "AcDbLinetypeTableRecord", name);
        body.pair(70, 0);
        body.pair(3, text);
        body.pair(72, 65);
        body.pair(73, 0);
        body.pair(40, "0.0");
    }
    body.end_table();

    let layer = body.table("LAYER", 1 + ops.len());
    for (name, colour) in std::iter::once(("0", 7)).chain(ops.iter().map(|op| (op.name(), layer_colour(*op)))) {
        body.record("LAYER", &layer, "AcDbLayerTableRecord", name);
        body.pair(70, 0);
        body.pair(62, colour);
        body.pair(6, "Continuous");
    }
    body.end_table();

    let style = body.table("STYLE", 1);
    body.record("STYLE", &style, "AcDbTextStyleTableRecord", "Standard");
    body.pair(70, 0);
    body.pair(40, "0.0");
    body.pair(41, "1.0");
    body.pair(50, "0.0");
    body.pair(71, 0);
    body.pair(42, "2.5");
    body.pair(3, "txt");
    body.pair(4, "");
    body.end_table();

    for name in ["VIEW", "UCS"] {
        body.table(name, 0);
        body.end_table();
    }

    let appid = body.table("APPID", 1);
    body.record("APPID", &appid, "AcDbRegAppTableRecord", "ACAD");
    body.pair(70, 0);
    body.end_table();

    body.table("DIMSTYLE", 0);
    body.pair(100, "AcDbDimStyleTable");
    body.end_table();

    let block_records = body.table("BLOCK_RECORD", 2);
    let model = body.record("BLOCK_RECORD", &block_records, "AcDbBlockTableRecord", "*Model_Space");
    let paper = body.record("BLOCK_RECORD", &block_records, "AcDbBlockTableRecord", "*Paper_Space");
    body.end_table();
    body.end_section();

    body.section("BLOCKS");
    for (owner, name, paper_space) in [(&model, "*Model_Space", false), (&paper, "*Paper_Space", true)] {
        body.entity("BLOCK", owner, paper_space, "0");
        body.pair(100, "AcDbBlockBegin");
        body.pair(2, name);
        body.pair(70, 0);
        body.point("0.0", "0.0", "0.0");
        body.pair(3, name);
        body.pair(1, "");
        body.entity("ENDBLK", owner, paper_space, "0");
        body.pair(100, "AcDbBlockEnd");
    }
    body.end_section();

    body.section("ENTITIES");
    for path in paths {
        body.entity("LWPOLYLINE", &model, false, path.operation.name());
        body.pair(100, "AcDbPolyline");
        body.pair(90, path.points.len());
        body.pair(70, u8::from(path.closed));
        body.pair(43, "0.0");
        for p in &path.points {
            body.pair(10, num(p.x));
            body.pair(20, num(p.y));
        }
    }
    body.end_section();

    body.section("OBJECTS");
    let root = body.handle();
    let group = body.handle();
    body.dictionary(&root, 0);
    body.pair(3, "ACAD_GROUP");
    body.pair(350, &group);
    body.dictionary(&group, &root);
    body.end_section();
    body.pair(0, "EOF");

    d.section("HEADER");
    d.pair(9, "$ACADVER");
    d.pair(1, "AC1015");
    d.pair(9, "$HANDSEED");
    d.pair(5, format!("{:X}", body.next_handle));
    d.pair(9, "$INSUNITS");
    d.pair(70, 4);
    d.pair(9, "$MEASUREMENT");
    d.pair(70, 1);
    d.pair(9, "$EXTMIN");
    d.point(num(extent.min.x), num(extent.min.y), "0.0");
    d.pair(9, "$EXTMAX");
    d.point(num(extent.max.x), num(extent.max.y), "0.0");
    d.end_section();
    d.out.push_str(&body.out);
    d.out
}
