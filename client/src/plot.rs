//! SVG plots of a simulated run (`reachguard-sim run … --plot DIR`): the
//! joint trajectories with the mode the cell chose over time; the robot's
//! reachable sets and the human's set in two projections at the closest call
//! of the run, as in the paper's Fig. 5–7; histograms of the service time
//! and round trip per major step.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use reachguard::verify::{ReachableSet, Verdict};

use crate::cell::{SampleRecord, TrajectoryReport};

type Failed = Box<dyn std::error::Error>;

fn mode_colour(chosen: &str) -> RGBColor {
    match chosen {
        "follow" => RGBColor(46, 160, 67),
        "restore" => RGBColor(31, 119, 180),
        c if c.starts_with("reduce") => RGBColor(255, 160, 40),
        "stop" | "brake" => RGBColor(214, 39, 40),
        _ => RGBColor(150, 150, 150),
    }
}

/// Joint positions over time (true), the person's nearest depth along the
/// curtain normal and the robot–person distance, on a background coloured
/// by the chosen mode: follow green, restore blue, reduce orange, stop and
/// braking red, nothing verified grey.
pub fn joints(report: &TrajectoryReport, curtain: f64, path: &Path) -> Result<(), Failed> {
    let s = &report.sample_trace;
    if s.is_empty() {
        return Err("the report has no trace (run with a trace)".into());
    }
    let t_end = s.last().map_or(1.0, |x| x.t).max(0.1);
    let root = SVGBackend::new(path, (1100, 760)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, bottom) = root.split_vertically(460);
    joints_and_modes(&top, report, t_end)?;
    person_and_distance(&bottom, s, curtain, t_end)?;
    root.present()?;
    Ok(())
}

/// The top panel of [`joints`]: every joint's position over time on the
/// background of the modes chosen.
fn joints_and_modes(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    report: &TrajectoryReport,
    t_end: f64,
) -> Result<(), Failed> {
    let s = &report.sample_trace;
    let (lo, hi) = s
        .iter()
        .flat_map(|x| x.q.iter())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &q| {
            (a.min(q), b.max(q))
        });
    let pad = 0.05 * (hi - lo).max(0.1);
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!("{} — joints and mode", report.name),
            ("sans-serif", 20),
        )
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..t_end, (lo - pad)..(hi + pad))?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc("q (rad)")
        .draw()?;
    let cycle = report
        .cycle_trace
        .windows(2)
        .map(|w| w[1].t - w[0].t)
        .next()
        .unwrap_or(0.1);
    chart.draw_series(report.cycle_trace.iter().map(|c| {
        Rectangle::new(
            [
                (c.t + cycle, lo - pad),
                ((c.t + 2.0 * cycle).min(t_end), hi + pad),
            ],
            mode_colour(&c.chosen).mix(0.18).filled(),
        )
    }))?;
    for j in 0..s[0].q.len() {
        let colour = Palette99::pick(j).to_rgba();
        chart
            .draw_series(LineSeries::new(
                s.iter().map(|x| (x.t, x.q[j])),
                colour.stroke_width(2),
            ))?
            .label(format!("q{}", j + 1))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// The bottom panel of [`joints`]: the person's nearest depth along the
/// curtain normal, the robot–person distance and the curtain at `curtain`,
/// m.
fn person_and_distance(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    s: &[SampleRecord],
    curtain: f64,
    t_end: f64,
) -> Result<(), Failed> {
    let dmax = s
        .iter()
        .map(|x| x.person_depth.max(x.distance))
        .fold(curtain, f64::max)
        .min(5.0);
    let mut chart = ChartBuilder::on(area)
        .caption(
            "person (nearest depth along the curtain normal) and robot–person distance",
            ("sans-serif", 16),
        )
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..t_end, 0.0..dmax * 1.05)?;
    chart.configure_mesh().x_desc("t (s)").y_desc("m").draw()?;
    chart
        .draw_series(LineSeries::new(
            s.iter().map(|x| (x.t, x.person_depth.min(dmax))),
            BLUE.stroke_width(2),
        ))?
        .label("person's nearest depth")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLUE.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(
            s.iter().map(|x| (x.t, x.distance.clamp(0.0, dmax))),
            RED.stroke_width(2),
        ))?
        .label("robot–person distance (true capsules)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], RED.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(
            [(0.0, curtain), (t_end, curtain)],
            BLACK.stroke_width(1),
        ))?
        .label("curtain")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// The vertices of the projection of a 3-D zonotope onto axes `(a, b)`: a
/// 2-D zonotope, its generators sorted by angle.
pub fn projection(
    center: [f64; 3],
    generators: &[[f64; 3]],
    a: usize,
    b: usize,
) -> Vec<(f64, f64)> {
    let mut g: Vec<(f64, f64)> = generators
        .iter()
        .map(|v| {
            let (x, y) = (v[a], v[b]);
            if y < 0.0 || (y == 0.0 && x < 0.0) {
                (-x, -y)
            } else {
                (x, y)
            }
        })
        .filter(|(x, y)| x.abs() + y.abs() > 0.0)
        .collect();
    g.sort_by(|p, q| p.1.atan2(p.0).total_cmp(&q.1.atan2(q.0)));
    let (sx, sy) = g
        .iter()
        .fold((0.0, 0.0), |(x, y), (gx, gy)| (x + gx, y + gy));
    let mut p = (center[a] - sx, center[b] - sy);
    let mut out = Vec::with_capacity(2 * g.len() + 1);
    out.push(p);
    for (gx, gy) in &g {
        p = (p.0 + 2.0 * gx, p.1 + 2.0 * gy);
        out.push(p);
    }
    for (gx, gy) in &g {
        p = (p.0 - 2.0 * gx, p.1 - 2.0 * gy);
        out.push(p);
    }
    out
}

/// The link sets of the verdicts in two projections (x–z side view, x–y top
/// view) with the human's set at the end of the last interval: every
/// verdict's sets at a few times, safe ones blue, unsafe red. `human` gives
/// the boundary `x = d − v (t_r + s + t)` as a function of `t` (the paper's
/// curtain: normal +x).
pub fn sets(
    verdicts: &[Verdict],
    human: &dyn Fn(f64) -> f64,
    title: &str,
    path: &Path,
) -> Result<(), Failed> {
    let root = SVGBackend::new(path, (1200, 620)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((1, 2));
    let all: Vec<(&Verdict, &ReachableSet)> = verdicts
        .iter()
        .flat_map(|v| v.sets.iter().flatten().map(move |s| (v, s)))
        .collect();
    if all.is_empty() {
        return Err("the verdicts carry no sets".into());
    }
    let t_last = all.iter().map(|(_, s)| s.t1).fold(0.0, f64::max);
    for (panel, (b, label)) in panels.iter().zip([(2usize, "z (m)"), (1usize, "y (m)")]) {
        let mut chart = ChartBuilder::on(panel)
            .caption(
                format!("{title}: x–{}", if b == 2 { "z (side)" } else { "y (top)" }),
                ("sans-serif", 18),
            )
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(50)
            .build_cartesian_2d(-1.2..1.4, -1.0..1.6)?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc(label)
            .draw()?;
        let boundary = human(t_last);
        chart
            .draw_series([Rectangle::new(
                [(boundary, -1.0), (1.4, 1.6)],
                RGBColor(214, 39, 40).mix(0.12).filled(),
            )])?
            .label(format!("human set at t = {t_last:.2} s"))
            .legend(|(x, y)| {
                Rectangle::new(
                    [(x, y - 5), (x + 18, y + 5)],
                    RGBColor(214, 39, 40).mix(0.3).filled(),
                )
            });
        for (v, s) in &all {
            // a few times: the first interval, every 10th, the last
            let k = (s.t0 / (s.t1 - s.t0).max(1e-9)).round() as usize;
            if !k.is_multiple_of(10) && (s.t1 - t_last).abs() > 1e-9 {
                continue;
            }
            let colour = if v.safe {
                RGBColor(31, 119, 180)
            } else {
                RGBColor(214, 39, 40)
            };
            chart.draw_series(s.links.iter().map(|l| {
                Polygon::new(
                    projection(l.center, &l.generators, 0, b),
                    colour.mix(0.15).filled(),
                )
            }))?;
        }
    }
    root.present()?;
    Ok(())
}

/// Histograms of the service time and the round trip per major step (µs).
pub fn times(report: &TrajectoryReport, path: &Path) -> Result<(), Failed> {
    let root = SVGBackend::new(path, (1000, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((1, 2));
    for (panel, (data, what)) in panels.iter().zip([
        (&report.service_us, "service time"),
        (&report.round_trip_us, "round trip"),
    ]) {
        let ms: Vec<f64> = data.iter().map(|&u| u as f64 / 1000.0).collect();
        let top = ms.iter().copied().fold(0.5, f64::max);
        let bins = 40usize;
        let width = top / bins as f64;
        let mut counts = vec![0u32; bins];
        for x in &ms {
            counts[((x / width) as usize).min(bins - 1)] += 1;
        }
        let most = counts.iter().copied().max().unwrap_or(1).max(1);
        let mut chart = ChartBuilder::on(panel)
            .caption(
                format!("{what} per major step ({} steps)", ms.len()),
                ("sans-serif", 16),
            )
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(45)
            .build_cartesian_2d(0.0..top * 1.02, 0u32..most + most / 10 + 1)?;
        chart.configure_mesh().x_desc("ms").y_desc("steps").draw()?;
        chart.draw_series(counts.iter().enumerate().map(|(i, &c)| {
            Rectangle::new(
                [(i as f64 * width, 0), ((i + 1) as f64 * width, c)],
                RGBColor(31, 119, 180).mix(0.7).filled(),
            )
        }))?;
    }
    root.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::projection;

    #[test]
    fn the_projection_of_a_box_is_its_rectangle() {
        let p = projection(
            [1.0, 2.0, 3.0],
            &[[0.5, 0.0, 0.0], [0.0, 0.0, 0.25], [0.0, 7.0, 0.0]],
            0,
            2,
        );
        let xs: Vec<f64> = p.iter().map(|v| v.0).collect();
        let zs: Vec<f64> = p.iter().map(|v| v.1).collect();
        let lo = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert_eq!((lo(&xs), hi(&xs)), (0.5, 1.5));
        assert_eq!((lo(&zs), hi(&zs)), (2.75, 3.25));
        assert_eq!(p.first(), p.last(), "a closed polygon");
    }
}
