//! Load cases as data: supports on regions, forces, pressures and gravity. The same text syntax serves the CLI
//! (`--fix "z<=2" --load "force=0,0,-1000@z>=90"`) and the job file (serde, regions as strings).
use std::fmt;

use serde::{Deserialize, Serialize};

use crate::error::ParseError;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Axis {
    X,
    Y,
    Z,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Op {
    Le,
    Ge,
    Lt,
    Gt,
}

/// `axis op value`, e.g. `z <= 2` (mm).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    pub axis: Axis,
    pub op: Op,
    pub value: f64,
}

impl Comparison {
    /// Whether `p` satisfies the comparison; points within `tol` of the plane count as on the inclusive side (and
    /// strict comparisons exclude them), so round-off never decides.
    pub fn contains(&self, p: [f64; 3], tol: f64) -> bool {
        let c = p[self.axis as usize];
        match self.op {
            Op::Le => c <= self.value + tol,
            Op::Ge => c >= self.value - tol,
            Op::Lt => c < self.value - tol,
            Op::Gt => c > self.value + tol,
        }
    }
}

/// A conjunction of comparisons (`z<=2&x>=0`); written and read as that text.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct Region {
    pub all: Vec<Comparison>,
}

impl Region {
    pub fn contains(&self, p: [f64; 3], tol: f64) -> bool {
        self.all.iter().all(|c| c.contains(p, tol))
    }

    /// Parses `z<=2`, `x>=0&x<=10` (also `,`-free `and`: `x>=0 and x<=10`). Spaces are ignored.
    pub fn parse(text: &str) -> Result<Self, ParseError> {
        let compact: String = text.split_whitespace().collect::<Vec<_>>().join(" ");
        if compact.is_empty() {
            return Err(ParseError::Empty { what: "region" });
        }
        let all = compact
            .replace(" and ", "&")
            .split('&')
            .map(|part| parse_comparison(part.trim(), text))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self { all })
    }
}

fn parse_comparison(part: &str, whole: &str) -> Result<Comparison, ParseError> {
    let bad = || ParseError::Comparison { text: whole.to_owned() };
    let part: String = part.chars().filter(|c| !c.is_whitespace()).collect();
    let mut chars = part.chars();
    let axis = match chars.next().map(|c| c.to_ascii_lowercase()) {
        Some('x') => Axis::X,
        Some('y') => Axis::Y,
        Some('z') => Axis::Z,
        _ => return Err(bad()),
    };
    let rest = chars.as_str();
    let (op, number) = if let Some(n) = rest.strip_prefix("<=") {
        (Op::Le, n)
    } else if let Some(n) = rest.strip_prefix(">=") {
        (Op::Ge, n)
    } else if let Some(n) = rest.strip_prefix('<') {
        (Op::Lt, n)
    } else if let Some(n) = rest.strip_prefix('>') {
        (Op::Gt, n)
    } else {
        return Err(bad());
    };
    let value: f64 = number
        .parse()
        .ok()
        .filter(|v: &f64| v.is_finite())
        .ok_or_else(|| ParseError::Number { text: whole.to_owned(), number: number.to_owned() })?;
    Ok(Comparison { axis, op, value })
}

impl fmt::Display for Region {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, c) in self.all.iter().enumerate() {
            if i > 0 {
                f.write_str("&")?;
            }
            let axis = ["x", "y", "z"][c.axis as usize];
            let op = match c.op {
                Op::Le => "<=",
                Op::Ge => ">=",
                Op::Lt => "<",
                Op::Gt => ">",
            };
            write!(f, "{axis}{op}{}", c.value)?;
        }
        Ok(())
    }
}

impl TryFrom<String> for Region {
    type Error = ParseError;
    fn try_from(s: String) -> Result<Self, Self::Error> {
        Self::parse(&s)
    }
}

impl From<Region> for String {
    fn from(r: Region) -> Self {
        r.to_string()
    }
}

/// Nodes inside `region` are held in the components flagged in `dofs` (x, y, z).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Support {
    pub region: Region,
    #[serde(default = "all_dofs")]
    pub dofs: [bool; 3],
}

fn all_dofs() -> [bool; 3] {
    [true; 3]
}

impl Support {
    /// `REGION` fixes all three components; `REGION:xy` only those named (a symmetry plane or a roller).
    pub fn parse(text: &str) -> Result<Self, ParseError> {
        let (region, dofs) = match text.rsplit_once(':') {
            Some((r, d)) => {
                let d = d.trim();
                let mut mask = [false; 3];
                for c in d.chars() {
                    match c.to_ascii_lowercase() {
                        'x' => mask[0] = true,
                        'y' => mask[1] = true,
                        'z' => mask[2] = true,
                        _ => return Err(ParseError::Dofs { text: text.to_owned(), dofs: d.to_owned() }),
                    }
                }
                if mask == [false; 3] {
                    return Err(ParseError::Dofs { text: text.to_owned(), dofs: d.to_owned() });
                }
                (r, mask)
            }
            None => (text, [true; 3]),
        };
        Ok(Self { region: Region::parse(region)?, dofs })
    }
}

/// Which boundary faces a surface load acts on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Surface {
    /// The shell's outer sheet; every boundary face when the mesh carries no sheet flags.
    #[default]
    Outer,
    /// The shell's inner sheet (e.g. internal pressure).
    Inner,
    /// Every boundary face.
    All,
}

/// One load of a case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Load {
    /// A total force (N) spread uniformly by area over the surface faces inside `region`.
    Force {
        total_n: [f64; 3],
        region: Region,
        #[serde(default)]
        surface: Surface,
    },
    /// A uniform pressure (MPa, positive pushes into the solid) on the surface, optionally only inside `region`.
    Pressure {
        mpa: f64,
        #[serde(default)]
        region: Option<Region>,
        #[serde(default)]
        surface: Surface,
    },
    /// Self-weight from the material density; `g_mm_s2` defaults to 9810 mm/s² down (−z).
    Gravity {
        #[serde(default = "down")]
        g_mm_s2: [f64; 3],
    },
}

fn down() -> [f64; 3] {
    [0.0, 0.0, -9810.0]
}

impl Load {
    /// Parses `force=FX,FY,FZ@REGION`, `pressure=P[@REGION]` or `gravity`.
    pub fn parse(text: &str) -> Result<Self, ParseError> {
        let t = text.trim();
        if t.is_empty() {
            return Err(ParseError::Empty { what: "load" });
        }
        if t.eq_ignore_ascii_case("gravity") {
            return Ok(Self::Gravity { g_mm_s2: down() });
        }
        let bad = || ParseError::Load { text: text.to_owned() };
        let (kind, value) = t.split_once('=').ok_or_else(bad)?;
        let (value, region) = match value.split_once('@') {
            Some((v, r)) => (v, Some(Region::parse(r)?)),
            None => (value, None),
        };
        let number = |s: &str| {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| ParseError::Number { text: text.to_owned(), number: s.trim().to_owned() })
        };
        match kind.trim().to_ascii_lowercase().as_str() {
            "force" => {
                let parts: Vec<&str> = value.split(',').collect();
                if parts.len() != 3 {
                    return Err(ParseError::ForceComponents { text: text.to_owned() });
                }
                let total_n = [number(parts[0])?, number(parts[1])?, number(parts[2])?];
                let region = region.ok_or_else(bad)?;
                Ok(Self::Force { total_n, region, surface: Surface::Outer })
            }
            "pressure" => Ok(Self::Pressure { mpa: number(value)?, region, surface: Surface::Outer }),
            _ => Err(bad()),
        }
    }
}

impl fmt::Display for Load {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Force { total_n, region, .. } => {
                write!(f, "force={},{},{}@{region}", total_n[0], total_n[1], total_n[2])
            }
            Self::Pressure { mpa, region: Some(r), .. } => write!(f, "pressure={mpa}@{r}"),
            Self::Pressure { mpa, region: None, .. } => write!(f, "pressure={mpa}"),
            Self::Gravity { .. } => f.write_str("gravity"),
        }
    }
}

/// Supports and loads of one analysis.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadCase {
    pub supports: Vec<Support>,
    pub loads: Vec<Load>,
}

impl LoadCase {
    /// From the CLI's repeated `--fix` and `--load` texts.
    pub fn parse<S: AsRef<str>>(fix: &[S], load: &[S]) -> Result<Self, ParseError> {
        Ok(Self {
            supports: fix.iter().map(|s| Support::parse(s.as_ref())).collect::<Result<_, _>>()?,
            loads: load.iter().map(|s| Load::parse(s.as_ref())).collect::<Result<_, _>>()?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_issue_syntax() {
        let case = LoadCase::parse(&["z<=2"], &["force=0,0,-1000@z>=90", "pressure=0.1", "gravity"]).unwrap();
        assert_eq!(case.supports[0].region.all, vec![Comparison { axis: Axis::Z, op: Op::Le, value: 2.0 }]);
        assert_eq!(case.supports[0].dofs, [true; 3]);
        match &case.loads[0] {
            Load::Force { total_n, region, .. } => {
                assert_eq!(*total_n, [0.0, 0.0, -1000.0]);
                assert_eq!(region.to_string(), "z>=90");
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(case.loads[1], Load::Pressure { mpa, region: None, .. } if mpa == 0.1));
        assert!(matches!(case.loads[2], Load::Gravity { g_mm_s2 } if g_mm_s2 == [0.0, 0.0, -9810.0]));
    }

    #[test]
    fn combined_regions_partial_supports_and_spaces() {
        let s = Support::parse(" x >= -1.5 & X < 3e1 : xz").unwrap();
        assert_eq!(s.dofs, [true, false, true]);
        assert_eq!(s.region.all.len(), 2);
        assert!(s.region.contains([0.0, 9.0, 9.0], 0.0));
        assert!(!s.region.contains([30.0, 0.0, 0.0], 0.0));
        assert!(Region::parse("x>=0 and y<=1").unwrap().contains([1.0, 0.5, 7.0], 0.0));
    }

    #[test]
    fn tolerance_keeps_nodes_on_the_plane() {
        let r = Region::parse("z<=2").unwrap();
        assert!(r.contains([0.0, 0.0, 2.0 + 1e-12], 1e-9));
        assert!(!Region::parse("z<2").unwrap().contains([0.0, 0.0, 2.0 - 1e-12], 1e-9));
    }

    #[test]
    fn errors_name_the_problem() {
        let e = |s: &str| Load::parse(s).unwrap_err().to_string();
        assert!(e("force=0,0@z>=1").contains("three components"));
        assert!(e("force=0,0,-1000").contains("force=FX,FY,FZ@REGION"));
        assert!(e("push=3").contains("expected"));
        assert!(e("pressure=abc").contains("`abc` is not a finite number"));
        assert!(e("pressure=inf").contains("not a finite number"));
        assert!(e("force=0,0,1@w>=2").contains("axis comparison"));
        assert!(Support::parse("z=<2").unwrap_err().to_string().contains("axis comparison"));
        assert!(Support::parse("z<=2:q").unwrap_err().to_string().contains("unknown fixed components"));
        assert!(Support::parse("").is_err());
    }

    #[test]
    fn json_round_trip_uses_the_text_form() {
        let case = LoadCase::parse(&["z<=2&x>=0"], &["force=1,2,3@y>=4", "pressure=0.5@z>=1"]).unwrap();
        let json = serde_json::to_string(&case).unwrap();
        assert!(json.contains("\"z<=2&x>=0\""), "{json}");
        let back: LoadCase = serde_json::from_str(&json).unwrap();
        assert_eq!(back, case);
        let bad = r#"{"supports":[{"region":"q<1"}],"loads":[]}"#;
        assert!(serde_json::from_str::<LoadCase>(bad).unwrap_err().to_string().contains("axis comparison"));
    }

    mod prop {
        use super::*;
        use proptest::prelude::*;
        proptest! {
            #[test]
            fn parsers_never_panic(s in ".{0,40}") {
                let _ = Load::parse(&s);
                let _ = Support::parse(&s);
            }
            #[test]
            fn region_text_round_trips(v in -1e6f64..1e6, axis in 0usize..3, op in 0usize..4) {
                let text = format!("{}{}{}", ["x","y","z"][axis], ["<=",">=","<",">"][op], v);
                let r = Region::parse(&text).unwrap();
                prop_assert_eq!(Region::parse(&r.to_string()).unwrap(), r);
            }
        }
    }
}
