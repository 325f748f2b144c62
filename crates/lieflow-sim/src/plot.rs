//! SVG plots with plotters' SVG back end. Text is written as SVG `<text>` elements with a
//! generic font family (`sans-serif`) that the viewer resolves: plotters is built without its
//! `ttf` feature, so no system font is loaded, measured or needed to draw.

use std::path::Path;

use plotters::prelude::*;

use crate::{Result, SimError, Trajectory};

/// One curve: a label and its points (x, y).
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The legend entry.
    pub label: String,
    /// The points, in drawing order.
    pub points: Vec<(f64, f64)>,
}

impl Series {
    /// A curve from two columns of a trajectory (x, y).
    pub fn from_columns(trajectory: &Trajectory, x: &str, y: &str) -> Result<Self> {
        let (xs, ys) = (trajectory.column(x)?, trajectory.column(y)?);
        Ok(Self {
            label: format!("{y} vs {x}"),
            points: xs.into_iter().zip(ys).collect(),
        })
    }

    /// A column of a trajectory against time.
    pub fn over_time(trajectory: &Trajectory, y: &str) -> Result<Self> {
        Ok(Self {
            label: y.to_string(),
            points: trajectory
                .times
                .iter()
                .copied()
                .zip(trajectory.column(y)?)
                .collect(),
        })
    }

    /// The same curve with another label.
    pub fn labelled(self, label: impl Into<String>) -> Self {
        Self {
            label: label.into(),
            ..self
        }
    }
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

/// The bounding box of the finite points, padded by 5 % (and widened when flat).
fn bounds(series: &[Series]) -> ((f64, f64), (f64, f64)) {
    let mut b = [
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    for &(x, y) in series.iter().flat_map(|s| &s.points) {
        if x.is_finite() && y.is_finite() {
            b = [b[0].min(x), b[1].max(x), b[2].min(y), b[3].max(y)];
        }
    }
    let pad = |lo: f64, hi: f64| {
        if !lo.is_finite() {
            return (-1.0, 1.0);
        }
        let w = (hi - lo).max(1e-12 * (1.0 + lo.abs()));
        (lo - 0.05 * w, hi + 0.05 * w)
    };
    (pad(b[0], b[1]), pad(b[2], b[3]))
}

/// Draws the curves into an 800 × 600 SVG file at `path` with a title, axis labels and a
/// legend.
pub fn plot_svg(
    path: impl AsRef<Path>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> Result<()> {
    let path = path.as_ref();
    let fail = |e: &dyn std::fmt::Display| SimError::Plot {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let ((x0, x1), (y0, y1)) = bounds(series);
    let root = SVGBackend::new(path, (800, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| fail(&e))?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .draw()
        .map_err(|e| fail(&e))?;
    for (k, s) in series.iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        let points = s
            .points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite());
        chart
            .draw_series(LineSeries::new(points, color.stroke_width(2)))
            .map_err(|e| fail(&e))?
            .label(s.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| fail(&e))?;
    root.present().map_err(|e| fail(&e))
}

/// Columns of a trajectory against time, in one SVG plot.
pub fn plot_columns(
    path: impl AsRef<Path>,
    title: &str,
    trajectory: &Trajectory,
    columns: &[&str],
) -> Result<()> {
    let series = columns
        .iter()
        .map(|c| Series::over_time(trajectory, c))
        .collect::<Result<Vec<_>>>()?;
    plot_svg(path, title, "t [s]", "", &series)
}

/// The three standard plots of a tracking run, written as `<dir>/<stem>_path.svg` (the
/// output y against the reference y_d in the plane of the first two outputs, and the states
/// `x1`, `x2` when there are such states — the robot's P₀), `<dir>/<stem>_errors.svg` (every
/// `e:` column against time) and `<dir>/<stem>_internal.svg` (the columns `internal` against
/// time). `dir` is created if it does not exist. Returns the files written.
pub fn plot_tracking(
    dir: impl AsRef<Path>,
    stem: &str,
    trajectory: &Trajectory,
    internal: &[&str],
) -> Result<Vec<std::path::PathBuf>> {
    let dir = dir.as_ref();
    std::fs::create_dir_all(dir).map_err(|e| SimError::Io {
        path: dir.display().to_string(),
        message: e.to_string(),
    })?;
    let outputs: Vec<String> = trajectory
        .names
        .iter()
        .filter_map(|n| n.strip_prefix("y:").map(str::to_string))
        .collect();
    let mut written = Vec::new();
    if outputs.len() >= 2 {
        let (a, b) = (&outputs[0], &outputs[1]);
        let mut series = vec![
            Series::from_columns(trajectory, &format!("y:{a}"), &format!("y:{b}"))?
                .labelled("output y"),
            Series::from_columns(trajectory, &format!("yd:{a}"), &format!("yd:{b}"))?
                .labelled("reference y_d"),
        ];
        let has = |n: &str| trajectory.names.iter().any(|m| m == n);
        if has("x1") && has("x2") && a != "x1" {
            series.push(Series::from_columns(trajectory, "x1", "x2")?.labelled("P0 = (x1, x2)"));
        }
        let file = dir.join(format!("{stem}_path.svg"));
        plot_svg(&file, &format!("{stem}: path"), a, b, &series)?;
        written.push(file);
    }
    let errors: Vec<&str> = trajectory
        .names
        .iter()
        .filter(|n| n.starts_with("e:"))
        .map(String::as_str)
        .collect();
    let file = dir.join(format!("{stem}_errors.svg"));
    plot_columns(
        &file,
        &format!("{stem}: tracking errors y_d - y"),
        trajectory,
        &errors,
    )?;
    written.push(file);
    if !internal.is_empty() {
        let file = dir.join(format!("{stem}_internal.svg"));
        plot_columns(
            &file,
            &format!("{stem}: internal states"),
            trajectory,
            internal,
        )?;
        written.push(file);
    }
    Ok(written)
}
