//! Bar charts of evaluation results (SVG, so no font files are needed).

use anyhow::{anyhow, Result};
use clarifind_eval::expressions::ConditionResult;
use plotters::prelude::*;
use std::path::Path;

const METRICS: [(&str, RGBColor); 4] = [
    ("R_H@1", RGBColor(31, 119, 180)),
    ("R_H@3", RGBColor(174, 199, 232)),
    ("L_H@1", RGBColor(255, 127, 14)),
    ("L_H@3", RGBColor(255, 187, 120)),
];

/// One group of four bars (room/location HIT@1/@3) per model and condition.
pub fn condition_bars(path: &Path, results: &[(String, ConditionResult)]) -> Result<()> {
    let groups: Vec<(String, [f64; 4])> = results
        .iter()
        .map(|(label, r)| {
            (
                format!("{label} / {}", r.condition.name()),
                [r.room.hit1, r.room.hit3, r.location.hit1, r.location.hit3],
            )
        })
        .collect();
    hit_bars(
        path,
        "Expression Dataset: HIT@k by model and condition",
        &groups,
    )
}

/// One group of four bars (room/location HIT@1/@3) per labelled result, under `caption`.
pub fn hit_bars(path: &Path, caption: &str, groups: &[(String, [f64; 4])]) -> Result<()> {
    let width = (120 + 90 * groups.len()).max(640) as u32;
    let root = SVGBackend::new(path, (width, 570)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
    let n = groups.len() as f64;
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(200)
        .y_label_area_size(50)
        // Head-room above 1 for the legend.
        .build_cartesian_2d(0f64..n, 0f64..1.2f64)
        .map_err(|e| anyhow!("{e}"))?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .y_desc("HIT")
        .draw()
        .map_err(|e| anyhow!("{e}"))?;
    // One label under the middle of each group (plotters places numeric ticks at round
    // values, not at categories).
    let style = ("sans-serif", 11)
        .into_font()
        .transform(FontTransform::Rotate90)
        .color(&BLACK);
    for (i, g) in groups.iter().enumerate() {
        let (x, y) = chart.backend_coord(&(i as f64 + 0.5, 0.0));
        root.draw(&Text::new(g.0.clone(), (x - 6, y + 6), style.clone()))
            .map_err(|e| anyhow!("{e}"))?;
    }
    for (m, (metric, colour)) in METRICS.iter().enumerate() {
        let bars = groups.iter().enumerate().map(|(i, g)| {
            let x0 = i as f64 + 0.1 + 0.2 * m as f64;
            Rectangle::new([(x0, 0.0), (x0 + 0.18, g.1[m])], colour.filled())
        });
        chart
            .draw_series(bars)
            .map_err(|e| anyhow!("{e}"))?
            .label(*metric)
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 10, y + 5)], colour.filled()));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| anyhow!("{e}"))?;
    root.present().map_err(|e| anyhow!("{e}"))?;
    Ok(())
}
