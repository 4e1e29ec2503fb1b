//! `sweep.png`: the reduction ratio error_l1(final)/error_l1(1) of every set against each
//! varied parameter (one panel per parameter, log scale), converged sets in green, the
//! others in red, the convergence threshold as a dashed line. Drawn with the result
//! writers' plotting helpers (font, atomic rendering) of [`result_files::plots`].

use crate::design::Axis;
use crate::manifest::SweepSpec;
use crate::outcome::SweepRow;
use plotters::prelude::*;
use result_files::plots::{bounds, font_available, render, FAMILY};
use std::path::Path;

/// Colour of converged sets.
const GREEN: RGBColor = RGBColor(44, 160, 44);
/// Colour of sets that did not converge.
const RED: RGBColor = RGBColor(214, 39, 40);

/// Plots the sweep's `rows` into `path`: one panel per parameter that takes more than one
/// value (or a single panel against the set index if none does). Sets without a positive
/// reduction (failed ones) are left out; an error if no set has one.
pub fn plot_sweep(path: &Path, spec: &SweepSpec, rows: &[SweepRow]) -> Result<(), String> {
    let varied: Vec<usize> = spec
        .params
        .iter()
        .enumerate()
        .filter(|(_, p)| match &p.axis {
            Axis::Values(v) => v.len() > 1,
            Axis::Uniform { .. } => true,
        })
        .map(|(j, _)| j)
        .collect();
    let points: Vec<(&SweepRow, f64)> = rows
        .iter()
        .filter_map(|r| Some((r, r.reduction.filter(|x| *x > 0.0 && x.is_finite())?)))
        .collect();
    if points.is_empty() {
        return Err(format!(
            "no set with a positive reduction to plot into {}",
            path.display()
        ));
    }
    let text = font_available();
    let threshold = spec.converged_ratio;
    let (lo, hi) = bounds(points.iter().map(|p| p.1).chain([threshold]));
    let panels = varied.len().max(1);
    let columns = (panels as f64).sqrt().ceil() as usize;
    let title = format!(
        "{} friction, {} law, {} trials: error_l1(final)/error_l1(1) of {} sets",
        spec.friction,
        spec.law,
        spec.trials,
        rows.len()
    );
    render(path, |root| {
        let body = if text {
            root.titled(&title, (FAMILY, 22))
                .map_err(|e| e.to_string())?
        } else {
            root.clone()
        };
        let areas = body.split_evenly((panels.div_ceil(columns), columns));
        for (panel, area) in areas.iter().take(panels).enumerate() {
            let column = varied.get(panel).copied();
            let label = column.map_or("set".into(), |j| spec.params[j].name.clone());
            let x = |r: &SweepRow| column.map_or(r.set as f64, |j| r.values[j]);
            let (x0, x1) = bounds(points.iter().map(|(r, _)| x(r)));
            let pad = ((x1 - x0) * 0.05).max(1e-9 * x0.abs().max(1.0));
            let mut builder = ChartBuilder::on(area);
            builder.margin(10);
            if text {
                builder.x_label_area_size(35).y_label_area_size(60);
            }
            let mut chart = builder
                .build_cartesian_2d(x0 - pad..x1 + pad, (lo / 2.0..hi * 2.0).log_scale())
                .map_err(|e| e.to_string())?;
            let mut mesh = chart.configure_mesh();
            if text {
                mesh.x_desc(label)
                    .y_desc("reduction")
                    .y_label_formatter(&|v| format!("{v:.0e}"))
                    .x_labels(5)
                    .label_style((FAMILY, 13));
            } else {
                mesh.x_labels(0).y_labels(0);
            }
            mesh.draw().map_err(|e| e.to_string())?;
            chart
                .draw_series(DashedLineSeries::new(
                    [(x0 - pad, threshold), (x1 + pad, threshold)],
                    8,
                    6,
                    BLACK.stroke_width(1),
                ))
                .map_err(|e| e.to_string())?;
            chart
                .draw_series(points.iter().map(|&(r, y)| {
                    let colour = if r.converged { GREEN } else { RED };
                    Circle::new((x(r), y), 3, colour.filled())
                }))
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    })
}
