//! PNG plots of an ILC experiment with plotters: the learning curve (error_l1 against trial,
//! log scale) and samples of trial errors and trial inputs over time, in the style of the
//! paper's Fig. 4/5 (a), (b), (c).
//!
//! Text needs a TrueType font, loaded from [`FONT_PATH`] (Debian package `fonts-dejavu-core`)
//! and registered with plotters as `sans-serif`. Without it the plots are drawn without any
//! text (no captions, tick labels or legends) and a warning is logged once; plotting never
//! fails for want of a font. Each PNG is drawn in memory, encoded with the `png` crate and
//! written atomically, so a reader never sees a half-written image.

use super::summary::SummaryRow;
use super::trial_csv::TrialSeries;
use atomic_write::Flush;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::io::{self, Write};
use std::path::Path;
use std::sync::OnceLock;

/// The TrueType font used for all text in plots.
pub const FONT_PATH: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

/// Family name the font is registered under.
pub const FAMILY: &str = "sans-serif";

/// Image size of every plot in pixels.
const SIZE: (u32, u32) = (1000, 750);

/// Line colours of the sampled trials, in order (dark to light ends of the learning).
const COLOURS: [RGBColor; 10] = [
    RGBColor(214, 39, 40),
    RGBColor(227, 119, 194),
    RGBColor(255, 127, 14),
    RGBColor(188, 189, 34),
    RGBColor(44, 160, 44),
    RGBColor(23, 190, 207),
    RGBColor(31, 119, 180),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(0, 0, 0),
];

/// Registers [`FONT_PATH`] with plotters on first use; true if text can be drawn. Logs a
/// warning (once) when the font is missing or invalid.
pub fn font_available() -> bool {
    static AVAILABLE: OnceLock<bool> = OnceLock::new();
    *AVAILABLE.get_or_init(|| {
        let registered = std::fs::read(FONT_PATH)
            .map_err(|e| e.to_string())
            .and_then(|bytes| {
                // plotters keeps fonts for the whole process; the font is loaded once.
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                plotters::style::register_font(FAMILY, FontStyle::Normal, bytes)
                    .map_err(|_| "not a valid TrueType font".to_owned())
            });
        match registered {
            Ok(()) => true,
            Err(reason) => {
                log::warn!(
                    "font {FONT_PATH} unavailable ({reason}); plots are drawn without text \
                     (install the Debian package fonts-dejavu-core)"
                );
                false
            }
        }
    })
}

/// What to plot from each sampled trial.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrialSignal {
    /// Tracking errors e_j = q_d,j − q_j \[rad\].
    Error,
    /// Input torques τ_j \[N·m\].
    Torque,
}

impl TrialSignal {
    fn values(self, series: &TrialSeries) -> &[Vec<f64>] {
        match self {
            Self::Error => &series.e,
            Self::Torque => &series.tau,
        }
    }

    fn axis_name(self, joint: usize) -> String {
        match self {
            Self::Error => format!("e{joint} [rad]"),
            Self::Torque => format!("tau{joint} [N m]"),
        }
    }
}

/// Plots error_l1 against trial number on a logarithmic y axis into `path`. Non-positive
/// values (which a log axis cannot show) are left out.
pub fn plot_error_vs_trial(path: &Path, rows: &[SummaryRow], title: &str) -> Result<(), String> {
    draw_error_vs_trial(path, &[("", rows)], title, font_available())
}

/// Plots the learning curves of several experiments into one figure (log scale), each a
/// line labelled by its name in a legend: the comparison of learning laws.
pub fn plot_error_vs_trial_compared(
    path: &Path,
    series: &[(&str, &[SummaryRow])],
    title: &str,
) -> Result<(), String> {
    draw_error_vs_trial(path, series, title, font_available())
}

/// [`plot_error_vs_trial_compared`], with text (caption, labels, legend) only if `text`; a
/// single series with an empty name gets no legend.
fn draw_error_vs_trial(
    path: &Path,
    series: &[(&str, &[SummaryRow])],
    title: &str,
    text: bool,
) -> Result<(), String> {
    let lines: Vec<(&str, Vec<(f64, f64)>)> = series
        .iter()
        .map(|(name, rows)| {
            let points = rows
                .iter()
                .filter(|r| r.error_l1 > 0.0 && r.error_l1.is_finite())
                .map(|r| (r.trial as f64, r.error_l1))
                .collect();
            (*name, points)
        })
        .collect();
    if lines.iter().all(|(_, points)| points.is_empty()) {
        return Err(format!(
            "no positive error_l1 to plot into {}",
            path.display()
        ));
    }
    render(path, |root| {
        let (lo, hi) = bounds(lines.iter().flat_map(|(_, p)| p.iter().map(|p| p.1)));
        let last = lines
            .iter()
            .filter_map(|(_, p)| p.last().map(|p| p.0))
            .fold(2.0, f64::max);
        let mut builder = ChartBuilder::on(root);
        builder.margin(20);
        if text {
            builder
                .caption(title, (FAMILY, 26))
                .x_label_area_size(45)
                .y_label_area_size(80);
        }
        let mut chart = builder
            .build_cartesian_2d(1.0..last, (lo / 1.5..hi * 1.5).log_scale())
            .map_err(|e| e.to_string())?;
        let mut mesh = chart.configure_mesh();
        if text {
            mesh.x_desc("trial")
                .x_label_formatter(&|v| format!("{v:.0}"))
                .y_desc("error_l1 = sum |e| h")
                .y_label_formatter(&|v| format!("{v:.0e}"))
                .label_style((FAMILY, 16));
        } else {
            mesh.x_labels(0).y_labels(0);
        }
        mesh.draw().map_err(|e| e.to_string())?;
        let single = lines.len() == 1;
        for (i, (name, points)) in lines.iter().enumerate() {
            let colour = if single {
                COLOURS[5]
            } else {
                COLOURS[i % COLOURS.len()]
            };
            let drawn = chart
                .draw_series(LineSeries::new(
                    points.iter().copied(),
                    colour.stroke_width(2),
                ))
                .map_err(|e| e.to_string())?;
            if !name.is_empty() {
                drawn.label(*name).legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2))
                });
            }
            if points.len() <= 200 {
                chart
                    .draw_series(points.iter().map(|&p| Circle::new(p, 3, colour.filled())))
                    .map_err(|e| e.to_string())?;
            }
        }
        if text && !(single && lines[0].0.is_empty()) {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font((FAMILY, 16))
                .draw()
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    })
}

/// Plots `signal` over time for each sampled trial, one panel per joint, into `path` (the
/// paper's Fig. 4/5 (b) for errors and (c) for inputs).
pub fn plot_trial_samples(
    path: &Path,
    samples: &[(u64, TrialSeries)],
    signal: TrialSignal,
    title: &str,
) -> Result<(), String> {
    draw_trial_samples(path, samples, signal, title, font_available())
}

/// [`plot_trial_samples`], with text (title, labels, legend) only if `text`.
fn draw_trial_samples(
    path: &Path,
    samples: &[(u64, TrialSeries)],
    signal: TrialSignal,
    title: &str,
    text: bool,
) -> Result<(), String> {
    let Some((_, first)) = samples.first() else {
        return Err(format!("no trials to plot into {}", path.display()));
    };
    let joints = signal.values(first).len();
    render(path, |root| {
        let body = if text {
            root.titled(title, (FAMILY, 26))
                .map_err(|e| e.to_string())?
        } else {
            root.clone()
        };
        let panels = body.split_evenly((joints, 1));
        for (j, panel) in panels.iter().enumerate() {
            let all = samples
                .iter()
                .flat_map(|(_, s)| signal.values(s)[j].iter().copied());
            let (lo, hi) = bounds(all);
            let pad = ((hi - lo) * 0.05).max(1e-12);
            let (t0, t1) = bounds(samples.iter().flat_map(|(_, s)| s.time.iter().copied()));
            let mut builder = ChartBuilder::on(panel);
            builder.margin(15);
            if text {
                builder.x_label_area_size(40).y_label_area_size(80);
            }
            let mut chart = builder
                .build_cartesian_2d(t0..t1.max(t0 + 1e-9), lo - pad..hi + pad)
                .map_err(|e| e.to_string())?;
            let mut mesh = chart.configure_mesh();
            if text {
                mesh.x_desc("time [s]")
                    .y_desc(signal.axis_name(j + 1))
                    .label_style((FAMILY, 15));
            } else {
                mesh.x_labels(0).y_labels(0);
            }
            mesh.draw().map_err(|e| e.to_string())?;
            for (i, (trial, series)) in samples.iter().enumerate() {
                let colour = COLOURS[i % COLOURS.len()];
                let line = series
                    .time
                    .iter()
                    .copied()
                    .zip(signal.values(series)[j].iter().copied());
                let drawn = chart
                    .draw_series(LineSeries::new(line, colour.stroke_width(2)))
                    .map_err(|e| e.to_string())?;
                if text {
                    drawn.label(format!("trial {trial}")).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                    });
                }
            }
            if text {
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .label_font((FAMILY, 14))
                    .position(SeriesLabelPosition::UpperRight)
                    .draw()
                    .map_err(|e| e.to_string())?;
            }
        }
        Ok(())
    })
}

/// Smallest and largest finite value (0..1 if there is none).
pub fn bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo <= hi {
        (lo, hi)
    } else {
        (0.0, 1.0)
    }
}

/// Draws with `draw` on a white canvas in memory and writes it to `path` as a PNG
/// (atomically: a reader never sees a half-written image).
pub fn render(
    path: &Path,
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), String>,
) -> Result<(), String> {
    let (width, height) = SIZE;
    let mut pixels = vec![0u8; 3 * width as usize * height as usize];
    let drawn = (|| {
        let root = BitMapBackend::with_buffer(&mut pixels, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        draw(&root)?;
        root.present().map_err(|e| e.to_string())
    })();
    drawn
        .and_then(|()| {
            atomic_write::write_atomically_with(path, Flush::PageCache, |out| {
                encode_png(out, &pixels, SIZE)
            })
            .map_err(|e| e.source.to_string())
        })
        .map_err(|e| format!("cannot write plot {}: {e}", path.display()))
}

/// Writes the 8-bit RGB `pixels` of an image of `size` (width, height) as a PNG.
fn encode_png(out: &mut dyn Write, pixels: &[u8], size: (u32, u32)) -> io::Result<()> {
    let mut encoder = png::Encoder::new(out, size.0, size.1);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(io::Error::other)?;
    writer.write_image_data(pixels).map_err(io::Error::other)?;
    writer.finish().map_err(io::Error::other)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series(scale: f64) -> TrialSeries {
        let time: Vec<f64> = (0..=100).map(|k| k as f64 * 0.01).collect();
        let e = vec![
            time.iter().map(|t| scale * (6.0 * t).sin()).collect(),
            time.iter().map(|t| -scale * t).collect(),
        ];
        TrialSeries {
            time,
            tau: e.clone(),
            e,
        }
    }

    fn is_png(path: &Path) -> bool {
        std::fs::read(path).is_ok_and(|b| b.starts_with(b"\x89PNG\r\n\x1a\n") && b.len() > 1000)
    }

    /// The share of pixels of the PNG at `path` that are not white, after checking that it
    /// decodes as an 8-bit RGB image of [`SIZE`].
    fn inked_share(path: &Path) -> f64 {
        let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
        let mut reader = png::Decoder::new(file).read_info().unwrap();
        let mut pixels = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut pixels).unwrap();
        assert_eq!((info.width, info.height), SIZE, "{}", path.display());
        assert_eq!(
            (info.color_type, info.bit_depth),
            (png::ColorType::Rgb, png::BitDepth::Eight)
        );
        let inked = pixels[..info.buffer_size()]
            .chunks_exact(3)
            .filter(|p| *p != [255, 255, 255])
            .count();
        inked as f64 / f64::from(SIZE.0 * SIZE.1)
    }

    #[test]
    fn writes_all_three_plots_and_no_temporary_files() {
        let dir = tempfile::tempdir().unwrap();
        let rows: Vec<SummaryRow> = (1..=30)
            .map(|i| SummaryRow {
                trial: i,
                error_l1: 0.26 * 0.8f64.powi(i as i32),
                error_max: 0.1,
                measured: None,
                parameters: Vec::new(),
                error_rms: vec![0.01, 0.02],
            })
            .collect();
        let curve = dir.path().join("error_vs_trial.png");
        plot_error_vs_trial(&curve, &rows, "test").unwrap();
        let samples = vec![(1, series(0.1)), (10, series(0.01))];
        let errors = dir.path().join("errors.png");
        plot_trial_samples(&errors, &samples, TrialSignal::Error, "errors").unwrap();
        let inputs = dir.path().join("inputs.png");
        plot_trial_samples(&inputs, &samples, TrialSignal::Torque, "inputs").unwrap();
        for p in [&curve, &errors, &inputs] {
            assert!(is_png(p), "{} is not a PNG", p.display());
            // Axes, grid and curves cover a few per cent of the canvas; a blank (all white)
            // or unfilled (all black) canvas fails.
            let share = inked_share(p);
            assert!(
                (0.005..0.5).contains(&share),
                "{}: {share} of the pixels are not white",
                p.display()
            );
        }
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names.len(), 3, "{names:?}");
    }

    #[test]
    fn without_a_font_plots_are_drawn_without_text() {
        let dir = tempfile::tempdir().unwrap();
        let rows = vec![SummaryRow {
            trial: 1,
            error_l1: 0.26,
            error_max: 0.1,
            measured: None,
            parameters: Vec::new(),
            error_rms: vec![0.01, 0.02],
        }];
        let curve = dir.path().join("error_vs_trial.png");
        draw_error_vs_trial(&curve, &[("", &rows)], "no text", false).unwrap();
        let errors = dir.path().join("errors.png");
        let samples = vec![(1, series(0.1))];
        draw_trial_samples(&errors, &samples, TrialSignal::Error, "no text", false).unwrap();
        assert!(is_png(&curve) && is_png(&errors));
    }

    #[test]
    fn nothing_to_plot_is_an_error_naming_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("e.png");
        assert!(plot_error_vs_trial(&p, &[], "t")
            .unwrap_err()
            .contains("e.png"));
        let err = plot_trial_samples(&p, &[], TrialSignal::Error, "t").unwrap_err();
        assert!(err.contains("e.png"));
    }
}
