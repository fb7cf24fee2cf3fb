//! The coverage curve: coverage against the number of poses in tour order, as SVG (plotters).

/// SVG line plot of coverage (%) against the number of poses.
pub fn coverage_plot_svg(count: &[f64], area: &[f64]) -> String {
    use plotters::prelude::*;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (640, 360)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let n = count.len().max(1);
        let lo = count.iter().chain(area).cloned().fold(100.0, f64::min).min(100.0);
        let y0 = (lo / 10.0).floor() * 10.0;
        let chart = ChartBuilder::on(&root)
            .margin(16)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .caption("coverage against poses in tour order", ("sans-serif", 18))
            .build_cartesian_2d(0f64..n as f64, y0.min(95.0)..100.5f64);
        if let Ok(mut chart) = chart {
            let _ = chart
                .configure_mesh()
                .x_desc("poses visited")
                .y_desc("coverage %")
                .draw();
            let pts = |v: &[f64]| -> Vec<(f64, f64)> {
                std::iter::once((0.0, 0.0f64.max(y0)))
                    .chain(v.iter().enumerate().map(|(k, c)| ((k + 1) as f64, *c)))
                    .collect()
            };
            let _ = chart
                .draw_series(LineSeries::new(pts(count), BLUE.stroke_width(2)))
                .map(|s| {
                    s.label("by face count")
                        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE))
                });
            let _ = chart
                .draw_series(LineSeries::new(pts(area), RED.stroke_width(2)))
                .map(|s| {
                    s.label("by area")
                        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED))
                });
            let _ = chart.draw_series(
                count
                    .iter()
                    .enumerate()
                    .map(|(k, c)| Circle::new(((k + 1) as f64, *c), 3, BLUE.filled())),
            );
            let _ = chart
                .configure_series_labels()
                .background_style(WHITE)
                .border_style(BLACK)
                .position(SeriesLabelPosition::LowerRight)
                .draw();
        }
        let _ = root.present();
    }
    svg
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plot_is_svg() {
        let svg = coverage_plot_svg(&[60.0, 90.0, 99.0], &[55.0, 88.0, 98.5]);
        assert!(svg.starts_with("<svg"), "{}", &svg[..40.min(svg.len())]);
        assert!(svg.contains("<polyline") || svg.contains("<path"));
    }
}
