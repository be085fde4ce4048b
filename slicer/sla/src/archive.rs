//! The Prusa `.sl1` archive: a zip holding
//!
//! * `config.ini` — what the printer reads (`jobDir`, `expTime`,
//!   `expTimeFirst`, `numFade`, `numSlow`, `numFast`, `layerHeight`,
//!   `printerModel`, `printTime`, `usedMaterial`, …), `key = value` lines
//!   sorted by key, as PrusaSlicer writes them;
//! * `prusaslicer.ini` — the slicer configuration, including the display keys
//!   readers need to place the pixels (`display_width`, `display_height`,
//!   `display_pixels_x`, `display_pixels_y`, `display_orientation`,
//!   `display_mirror_x`, `display_mirror_y`);
//! * one 8-bit greyscale PNG per layer named `<jobDir>00000.png`, …;
//! * `thumbnail/thumbnail400x400.png` and `thumbnail/thumbnail800x480.png`.
use std::collections::BTreeMap;
use std::io::{Seek, Write};

use dualtile_profiles::{Resin, SlaPrinter};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipWriter};

use crate::display::prusa_display;
use crate::raster::GreyImage;
use crate::{RenderedLayer, SlaError, SlaPlan, preview};

/// Thumbnail sizes PrusaSlicer's SL1 profiles ask for.
pub const THUMBNAILS: [(u32, u32); 2] = [(400, 400), (800, 480)];

/// Names and provenance written into the archive.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct ArchiveMeta {
    /// `jobDir`: the layer images' name prefix (the output file's stem).
    pub job_name: String,
    pub printer_profile: String,
    pub material_profile: String,
    pub print_profile: String,
    /// `fileCreationTimestamp`, e.g. `2026-12-12 at 16:29:00 UTC`.
    pub timestamp: String,
}

impl ArchiveMeta {
    pub fn new(job_name: &str, printer_profile: &str, material_profile: &str) -> Self {
        Self {
            job_name: sanitize(job_name),
            printer_profile: printer_profile.to_owned(),
            material_profile: material_profile.to_owned(),
            print_profile: "dualtile".to_owned(),
            timestamp: utc_timestamp(std::time::SystemTime::now()),
        }
    }

    #[must_use]
    pub fn with_timestamp(mut self, timestamp: &str) -> Self {
        timestamp.clone_into(&mut self.timestamp);
        self
    }
}

/// `jobDir` must be a plain file-name stem.
fn sanitize(name: &str) -> String {
    let clean: String =
        name.chars().map(|c| if c.is_ascii_alphanumeric() || "-_.".contains(c) { c } else { '_' }).collect();
    if clean.is_empty() { "dualtile".to_owned() } else { clean }
}

/// Estimates written into `config.ini`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrintStats {
    pub layers: usize,
    pub num_fade: u32,
    pub num_slow: usize,
    pub num_fast: usize,
    /// Exposure plus tilt time, seconds.
    pub print_time_s: f64,
    /// Lit volume, millilitres.
    pub used_material_ml: f64,
}

/// Exposure fades linearly from the first-layer time to the normal one over
/// the fade layers; the first `slow_layers` use the slow tilt.
pub fn print_stats(plan: &SlaPlan, layers: &[RenderedLayer], printer: &SlaPrinter, resin: &Resin) -> PrintStats {
    let e = &resin.exposure;
    let n = layers.len();
    let num_slow = (printer.layers.slow_layers as usize).min(n);
    let fade = e.fade_layers.max(1) as f64;
    let print_time_s = (0..n)
        .map(|k| {
            let exposure = if (k as u32) < e.fade_layers.max(1) {
                e.first_layer_exposure_s + (e.exposure_s - e.first_layer_exposure_s) * k as f64 / fade
            } else {
                e.exposure_s
            };
            let tilt = if k < num_slow { printer.timing.slow_tilt_s } else { printer.timing.fast_tilt_s };
            exposure + tilt
        })
        .sum();
    let lit: f64 = layers.iter().map(|l| l.lit_pixels).sum();
    PrintStats {
        layers: n,
        num_fade: e.fade_layers,
        num_slow,
        num_fast: n - num_slow,
        print_time_s,
        used_material_ml: lit * plan.map.pixel_area_mm2() * plan.layer_height_mm / 1000.0,
    }
}

fn num(v: f64) -> String {
    // Short, locale-free and round-tripping; PrusaSlicer writes e.g. `0.05`.
    let rounded = (v * 1e6).round() / 1e6;
    format!("{rounded}")
}

/// The `config.ini` the printer reads.
pub fn config_ini(
    printer: &SlaPrinter,
    resin: &Resin,
    meta: &ArchiveMeta,
    stats: &PrintStats,
) -> BTreeMap<String, String> {
    let e = &resin.exposure;
    let mut m = BTreeMap::new();
    let mut put = |k: &str, v: String| {
        m.insert(k.to_owned(), v);
    };
    put("action", "print".into());
    put("expTime", num(e.exposure_s));
    put("expTimeFirst", num(e.first_layer_exposure_s));
    put("expUserProfile", "0".into());
    put("fileCreationTimestamp", meta.timestamp.clone());
    put("hollow", "0".into());
    put("jobDir", meta.job_name.clone());
    put("layerHeight", num(printer.layers.layer_height_mm));
    put("materialName", meta.material_profile.clone());
    put("numFade", stats.num_fade.to_string());
    put("numFast", stats.num_fast.to_string());
    put("numSlow", stats.num_slow.to_string());
    put("printProfile", meta.print_profile.clone());
    put("printTime", format!("{:.0}", stats.print_time_s));
    put("printerModel", printer.printer_model.clone());
    put("printerProfile", meta.printer_profile.clone());
    put("printerVariant", "default".into());
    put("prusaSlicerVersion", format!("dualtile {}", env!("CARGO_PKG_VERSION")));
    put("usedMaterial", format!("{:.6}", stats.used_material_ml));
    m
}

/// The `prusaslicer.ini` that PrusaSlicer's and UVtools' readers take the
/// display and print settings from.
pub fn prusaslicer_ini(
    printer: &SlaPrinter,
    resin: &Resin,
    meta: &ArchiveMeta,
    plan: &SlaPlan,
) -> BTreeMap<String, String> {
    let d = prusa_display(&printer.display);
    let s = &printer.supports;
    let e = &resin.exposure;
    let flag = |b: bool| if b { "1" } else { "0" }.to_owned();
    let (w, h) = (d.display_width / 2.0, d.display_height / 2.0);
    let mut m = BTreeMap::new();
    let mut put = |k: &str, v: String| {
        m.insert(k.to_owned(), v);
    };
    put("absolute_correction", "0".into());
    put("area_fill", "50".into());
    put(
        "bed_shape",
        format!("{}x{},{}x{},{}x{},{}x{}", num(-w), num(-h), num(w), num(-h), num(w), num(h), num(-w), num(h)),
    );
    put("display_height", num(d.display_height));
    put("display_mirror_x", flag(d.mirror_x));
    put("display_mirror_y", flag(d.mirror_y));
    put("display_orientation", if d.portrait { "portrait" } else { "landscape" }.into());
    put("display_pixels_x", d.display_pixels_x.to_string());
    put("display_pixels_y", d.display_pixels_y.to_string());
    put("display_width", num(d.display_width));
    put("elefant_foot_compensation", "0".into());
    put("exposure_time", num(e.exposure_s));
    put("faded_layers", e.fade_layers.to_string());
    put("fast_tilt_time", num(printer.timing.fast_tilt_s));
    put("gamma_correction", "1".into());
    put("initial_exposure_time", num(e.first_layer_exposure_s));
    put("initial_layer_height", num(printer.layers.layer_height_mm));
    put("layer_height", num(printer.layers.layer_height_mm));
    put("material_density", num(resin.density_g_cm3));
    put("material_print_speed", "fast".into());
    put("max_exposure_time", "120".into());
    put("max_initial_exposure_time", "600".into());
    put("max_print_height", num(printer.display.max_print_height_mm));
    put("min_exposure_time", "0.1".into());
    put("min_initial_exposure_time", "0.1".into());
    put("pad_enable", flag(!plan.tree.pad.is_empty()));
    put("pad_wall_thickness", num(s.pad_thickness_mm));
    put("printer_model", printer.printer_model.clone());
    put("printer_settings_id", meta.printer_profile.clone());
    put("printer_technology", "SLA".into());
    put("printer_variant", "default".into());
    put("relative_correction", "1,1".into());
    put("relative_correction_x", "1".into());
    put("relative_correction_y", "1".into());
    put("relative_correction_z", "1".into());
    put("sla_material_settings_id", meta.material_profile.clone());
    put("sla_print_settings_id", meta.print_profile.clone());
    put("slow_tilt_time", num(printer.timing.slow_tilt_s));
    put("support_base_diameter", num(s.base_diameter_mm));
    put("support_head_front_diameter", num(s.tip_diameter_mm));
    put("support_object_elevation", num(s.elevation_mm));
    put("support_pillar_diameter", num(s.pillar_diameter_mm));
    put("supports_enable", flag(!plan.tree.pillars.is_empty()));
    put("thumbnails", THUMBNAILS.iter().map(|(w, h)| format!("{w}x{h}")).collect::<Vec<_>>().join(","));
    m
}

fn to_ini(map: &BTreeMap<String, String>) -> String {
    let mut out = String::new();
    for (k, v) in map {
        out.push_str(k);
        out.push_str(" = ");
        out.push_str(v);
        out.push('\n');
    }
    out
}

/// The name of layer `index`'s image.
pub fn layer_name(job: &str, index: usize) -> String {
    format!("{job}{index:05}.png")
}

/// 8-bit greyscale PNG, tuned for speed: fdeflate's fast mode and the Sub
/// filter (cheap, and good on anti-aliased edges and long runs).
pub fn encode_grey_png(image: &GreyImage) -> Result<Vec<u8>, SlaError> {
    let mut out = Vec::with_capacity(4096);
    let mut encoder = png::Encoder::new(&mut out, image.width, image.height);
    encoder.set_color(png::ColorType::Grayscale);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Fast);
    encoder.set_filter(png::Filter::Sub);
    let mut writer = encoder.write_header().map_err(|e| SlaError::Png(e.to_string()))?;
    writer.write_image_data(&image.pixels).map_err(|e| SlaError::Png(e.to_string()))?;
    writer.finish().map_err(|e| SlaError::Png(e.to_string()))?;
    Ok(out)
}

/// Writes the whole archive; returns the statistics it states.
pub fn write_sl1<W: Write + Seek>(
    out: W,
    plan: &SlaPlan,
    layers: &[RenderedLayer],
    printer: &SlaPrinter,
    resin: &Resin,
    meta: &ArchiveMeta,
) -> Result<PrintStats, SlaError> {
    let stats = print_stats(plan, layers, printer, resin);
    let mut zip = ZipWriter::new(out);
    let text = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated);
    // PNGs are compressed already: storing them keeps writing fast.
    let stored = SimpleFileOptions::default().compression_method(CompressionMethod::Stored);
    zip.start_file("config.ini", text)?;
    zip.write_all(to_ini(&config_ini(printer, resin, meta, &stats)).as_bytes())?;
    zip.start_file("prusaslicer.ini", text)?;
    zip.write_all(to_ini(&prusaslicer_ini(printer, resin, meta, plan)).as_bytes())?;
    for (i, layer) in layers.iter().enumerate() {
        zip.start_file(layer_name(&meta.job_name, i), stored)?;
        zip.write_all(&layer.png)?;
    }
    for (w, h) in THUMBNAILS {
        let png = preview::render(plan, w, h)?;
        zip.start_file(format!("thumbnail/thumbnail{w}x{h}.png"), stored)?;
        zip.write_all(&png)?;
    }
    zip.finish()?;
    Ok(stats)
}

/// `YYYY-MM-DD at HH:MM:SS UTC`, the form PrusaSlicer writes.
pub fn utc_timestamp(t: std::time::SystemTime) -> String {
    let secs = t.duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs());
    let (days, rem) = ((secs / 86_400) as i64, secs % 86_400);
    // Civil date from days since 1970-01-01 (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02} at {:02}:{:02}:{:02} UTC", rem / 3600, rem % 3600 / 60, rem % 60)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timestamps_are_civil_utc() {
        let t = std::time::UNIX_EPOCH + std::time::Duration::from_secs(1_611_374_856);
        assert_eq!(utc_timestamp(t), "2021-01-23 at 04:07:36 UTC");
        assert_eq!(utc_timestamp(std::time::UNIX_EPOCH), "1970-01-01 at 00:00:00 UTC");
    }

    #[test]
    fn layer_names_have_five_digits() {
        assert_eq!(layer_name("cube", 0), "cube00000.png");
        assert_eq!(layer_name("cube", 1234), "cube01234.png");
    }

    #[test]
    fn job_names_become_plain_stems() {
        assert_eq!(sanitize("my part/v2 (final)"), "my_part_v2__final_");
        assert_eq!(sanitize(""), "dualtile");
    }

    #[test]
    fn grey_pngs_decode_to_the_same_pixels() {
        let mut image = GreyImage::black(37, 11);
        for (i, p) in image.pixels.iter_mut().enumerate() {
            *p = (i * 7 % 256) as u8;
        }
        let png = encode_grey_png(&image).unwrap();
        let decoder = png::Decoder::new(std::io::Cursor::new(png));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height, info.color_type), (37, 11, png::ColorType::Grayscale));
        assert_eq!(&buf[..info.buffer_size()], image.pixels.as_slice());
    }
}
