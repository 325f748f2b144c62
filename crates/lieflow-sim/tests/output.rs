//! CSV and SVG output, and parallel sweeps that return bit for bit what serial ones do.

#![expect(clippy::expect_used, reason = "a test fails loudly on a broken setup")]

use lieflow_sim::{
    Direction, LinearOde, LookAheadScenario, Series, Settings, SweepOptions, look_ahead_run,
    plot_svg, plot_tracking, simulate, sweep, to_csv, write_csv,
};

/// A fresh directory under the system's temporary directory.
fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("lieflow-sim-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

#[test]
fn csv_has_a_header_naming_the_states_and_round_trips_the_numbers() {
    let ode = LinearOde::harmonic_oscillator(2.0).expect("ode");
    let settings = Settings::dopri5(1e-8, 1e-10)
        .and_then(|s| s.with_output_every(0.25))
        .expect("settings");
    let sim = simulate(&ode, &[1.0, 0.0], 0.0, 1.0, &settings, &[]).expect("run");
    let text = to_csv(&sim.trajectory);
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,x1,x2"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().expect("a number")).collect())
        .collect();
    assert_eq!(rows.len(), 5);
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row[0], sim.trajectory.times[k]);
        assert_eq!(row[1..], sim.trajectory.rows[k][..]);
    }
    let dir = scratch("csv");
    let file = dir.join("oscillator.csv");
    write_csv(&file, &sim.trajectory).expect("written");
    assert_eq!(std::fs::read_to_string(&file).expect("read"), text);
    assert!(write_csv(dir.join("missing/dir/x.csv"), &sim.trajectory).is_err());
}

#[test]
fn svg_plots_need_no_fonts_and_show_paths_errors_and_internal_states() {
    let mut scenario = LookAheadScenario::new(Direction::Backward).expect("scenario");
    scenario.duration = 3.0;
    scenario.initial_offset = [0.05, 0.05];
    let sim = look_ahead_run(&scenario).expect("run");
    let header = to_csv(&sim.trajectory);
    let header = header.lines().next().expect("header");
    assert!(
        header.starts_with("t,x1,x2,theta1,theta2,eta1,eta2,y:xr1,y:xr2,yd:xr1"),
        "{header}"
    );
    let dir = scratch("svg");
    let files = plot_tracking(
        &dir,
        "look_ahead",
        &sim.trajectory,
        &["phi", "theta1", "theta2"],
    )
    .expect("plots");
    assert_eq!(files.len(), 3);
    for file in &files {
        let svg = std::fs::read_to_string(file).expect("read");
        assert!(svg.starts_with("<svg"), "{}", file.display());
        // Text as SVG <text> elements with a generic family: nothing to rasterise.
        assert!(svg.contains("<text") && svg.contains("sans-serif"));
        assert!(svg.contains("<polyline"));
    }
    let path = std::fs::read_to_string(&files[0]).expect("read");
    assert!(path.contains("reference y_d") && path.contains("P0 = (x1, x2)"));
    let bad = Series {
        label: "nan".into(),
        points: vec![(0.0, f64::NAN), (1.0, 1.0)],
    };
    plot_svg(
        dir.join("nan.svg"),
        "non-finite points are skipped",
        "x",
        "y",
        &[bad],
    )
    .expect("plot");
}

#[test]
fn a_parallel_sweep_is_bit_identical_to_a_serial_one() {
    let headings = [0.2, 0.6, 1.0, -0.8];
    let run = |&phi0: &f64| {
        let mut scenario = LookAheadScenario::new(Direction::Forward).expect("scenario");
        scenario.initial_heading = phi0;
        scenario.duration = 2.0;
        look_ahead_run(&scenario).expect("run")
    };
    let parallel = sweep(&headings, SweepOptions::default(), run);
    let serial = sweep(
        &headings,
        SweepOptions {
            parallel: false,
            progress: false,
        },
        run,
    );
    assert_eq!(parallel.len(), 4);
    for (p, s) in parallel.iter().zip(&serial) {
        assert_eq!(p, s);
        let bits = |sim: &lieflow_sim::Simulation| -> Vec<u64> {
            sim.trajectory
                .rows
                .iter()
                .flatten()
                .map(|v| v.to_bits())
                .collect()
        };
        assert_eq!(bits(p), bits(s));
    }
    let phi0: Vec<f64> = parallel
        .iter()
        .map(|sim| sim.trajectory.column("phi").expect("phi")[0])
        .collect();
    for (got, want) in phi0.iter().zip(headings) {
        assert!((got - want).abs() < 1e-15, "{got} vs {want}");
    }
}
