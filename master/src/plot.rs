//! `series.svg`: every column of a run's series.csv against time, one small panel each, so
//! that a run can be looked at without a plotting tool. `master plot DIR` redraws it.

use std::path::Path;

use plotters::prelude::*;

/// A series.csv: its header and its columns of numbers; a column of text (a String output)
/// is left out, as there is nothing to draw of it.
fn read(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<String> = crate::series::split(lines.next().ok_or_else(|| format!("{} is empty", path.display()))?);
    let mut columns: Vec<Option<Vec<f64>>> = vec![Some(Vec::new()); header.len()];
    for (k, line) in lines.enumerate() {
        for (c, cell) in crate::series::split(line).iter().enumerate().take(header.len()) {
            match (cell.parse::<f64>(), c) {
                (Ok(v), _) => columns[c].iter_mut().for_each(|col| col.push(v)),
                (Err(_), 0) => return Err(format!("{}: line {}: the time '{cell}' is not a number", path.display(), k + 2)),
                (Err(_), _) => columns[c] = None,
            }
        }
    }
    let (header, columns) = header.into_iter().zip(columns).filter_map(|(h, c)| c.map(|c| (h, c))).unzip();
    Ok((header, columns))
}

/// Draw `series.csv` of a run directory into `out` (SVG).
pub fn plot_series(run_dir: &Path, out: &Path) -> Result<(), String> {
    let (header, columns) = read(&run_dir.join("series.csv"))?;
    if header.len() < 2 || columns[0].len() < 2 {
        return Err(format!("{} has no output columns or fewer than two rows to plot", run_dir.join("series.csv").display()));
    }
    let panels = header.len() - 1;
    let (width, panel_height) = (900u32, 170u32);
    let root = SVGBackend::new(out, (width, panel_height * panels as u32)).into_drawing_area();
    let fail = |e: &dyn std::fmt::Display| format!("cannot draw {}: {e}", out.display());
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let time = &columns[0];
    let (t0, t1) = (time[0], time[time.len() - 1]);
    for (area, c) in root.split_evenly((panels, 1)).iter().zip(1..) {
        let values = &columns[c];
        let (mut lo, mut hi) = values.iter().fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        if hi - lo < 1e-12 * (1.0 + hi.abs()) {
            lo -= 0.5 * (1.0 + lo.abs());
            hi += 0.5 * (1.0 + hi.abs());
        }
        let pad = 0.05 * (hi - lo);
        let mut chart = ChartBuilder::on(area)
            .caption(&header[c], ("sans-serif", 14))
            .margin(6)
            .x_label_area_size(22)
            .y_label_area_size(70)
            .build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad))
            .map_err(|e| fail(&e))?;
        chart.configure_mesh().x_labels(8).y_labels(4).x_desc("time (s)").draw().map_err(|e| fail(&e))?;
        chart.draw_series(LineSeries::new(time.iter().copied().zip(values.iter().copied()), &BLUE)).map_err(|e| fail(&e))?;
    }
    root.present().map_err(|e| fail(&e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_every_column_and_refuses_an_empty_series() {
        let dir = std::env::temp_dir().join(format!("plot-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("series.csv"), "time,a.x,b.y\n0.0,1.0,5.0\n0.5,2.0,5.0\n1.0,0.5,5.0\n").unwrap();
        plot_series(&dir, &dir.join("series.svg")).unwrap();
        let svg = std::fs::read_to_string(dir.join("series.svg")).unwrap();
        assert!(svg.contains("a.x") && svg.contains("b.y") && svg.contains("<polyline"), "{svg:.300}");
        // A String output's column, quoted text, is left out.
        std::fs::write(dir.join("series.csv"), "time,a.x,a.s\n0.0,1.0,\"x, y\"\n0.5,2.0,\"z\"\n").unwrap();
        plot_series(&dir, &dir.join("text.svg")).unwrap();
        let svg = std::fs::read_to_string(dir.join("text.svg")).unwrap();
        assert!(svg.contains("a.x") && !svg.contains("a.s"), "{svg:.300}");
        std::fs::write(dir.join("series.csv"), "time\n0.0\n").unwrap();
        assert!(plot_series(&dir, &dir.join("x.svg")).unwrap_err().contains("no output columns"));
    }
}
